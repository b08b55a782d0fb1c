"""dist/hydroarm_system.ssp and dist/hydroarm_hydraulic.ssp: each SystemStructure.ssd is valid against the SSP 1.0 schema
(tests/ssp-schema, modelica/ssp-standard v1.0.1, BSD-2-Clause: see the LICENSE.txt there),
checked with xmllint, and each system carries the vendor annotation OpenModelica's OMSimulator
reads its kind from (a fixed-step master at the controller's sampling step, 0.5 ms for the
hydraulic system: the step its accuracy needs)."""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fmu_info  # noqa: E402

SCHEMA = pathlib.Path(__file__).resolve().parents[1] / "ssp-schema" / "SystemStructureDescription.xsd"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}


# (archive, the master's step: None = the controller's sampling step)
SYSTEMS = [("hydroarm_system.ssp", None), ("hydroarm_hydraulic.ssp", 5e-4)]


@pytest.fixture(scope="module", params=SYSTEMS, ids=[s for s, _ in SYSTEMS])
def system(request) -> tuple[str, float | None]:
    return request.param


@pytest.fixture(scope="module")
def ssd_text(system) -> str:
    ssp = fmu_info.dist_dir() / system[0]
    if not ssp.exists():
        pytest.fail(f"{ssp} missing: run `hydroarm package --out dist` (and tools/hydraulic_circuit/build.sh, `hydroarm ssp`)")
    with zipfile.ZipFile(ssp) as z:
        return z.read("SystemStructure.ssd").decode("utf-8")


def xmllint_errors(ssd: str, tmp_path: pathlib.Path) -> str | None:
    """None if the document validates against SSP 1.0, else xmllint's messages."""
    xmllint = shutil.which("xmllint")
    if xmllint is None:
        if os.environ.get("HYDROARM_REQUIRE_PLATFORMS") == "1":
            pytest.fail("xmllint not installed (Debian: libxml2-utils)")
        pytest.skip("xmllint not installed (Debian: libxml2-utils; tests/run.sh installs it)")
    doc = tmp_path / "SystemStructure.ssd"
    doc.write_text(ssd, encoding="utf-8")
    r = subprocess.run([xmllint, "--noout", "--nonet", "--schema", str(SCHEMA), str(doc)],
                       capture_output=True, text=True)
    return None if r.returncode == 0 else r.stderr


def test_ssd_is_valid_ssp_1_0(ssd_text, tmp_path):
    errors = xmllint_errors(ssd_text, tmp_path)
    assert errors is None, errors


def test_schema_check_rejects_a_misplaced_annotation(ssd_text, tmp_path):
    """The check can fail: ssd:Annotations before ssd:Elements breaks TSystem's sequence."""
    start, end = ssd_text.index("    <ssd:Annotations>"), ssd_text.index("</ssd:Annotations>\n") + len("</ssd:Annotations>\n")
    annotation = ssd_text[start:end]
    moved = (ssd_text[:start] + ssd_text[end:]).replace("    <ssd:Elements>", annotation + "    <ssd:Elements>", 1)
    assert moved != ssd_text
    assert xmllint_errors(moved, tmp_path) is not None, "a misplaced ssd:Annotations validated"


def test_every_system_has_the_openmodelica_annotation(ssd_text, system, unzip_root):
    root = ET.fromstring(ssd_text)
    assert root.get("version") == "1.0"
    systems = root.findall(".//ssd:System", NS)
    assert systems
    step = system[1] or fmu_info.load(fmu_info.dist_dir() / "hydroarm_controller.fmu", unzip_root).step
    for system in systems:
        last = list(system)[-1]
        assert last.tag == f"{{{NS['ssd']}}}Annotations", f"{system.get('name')}: ssd:Annotations is not last"
        vendor = [a for a in last.findall("ssc:Annotation", NS) if a.get("type") == "org.openmodelica"]
        assert len(vendor) == 1, f"{system.get('name')}: no ssc:Annotation type=org.openmodelica"
        master = vendor[0].find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
        assert master is not None, f"{system.get('name')}: no oms:SimulationInformation/oms:FixedStepMaster"
        assert master.get("description") == "oms-ma"
        assert float(master.get("stepSize")) == step, (master.get("stepSize"), step)
