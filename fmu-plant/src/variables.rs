//! The plant's variables, each declared once. Value references come in blocks of ten
//! (`tau[i]` = 9 + i, `q[i]` = 99 + i, ...). Starts are the library's defaults as
//! `Plant::new()` holds them (`Model::paper()`, `PlantConfig::default()`, waypoint 1 at rest).
use crate::{Plant, NCYL};
use hydroarm_fmi_export::{field, place, Declarations};
use hydroarm_model::kinematics::ToolPose;
use hydroarm_model::N;

/// Component `k` of the tool pose as the `ee.*` outputs list it: x, y, z (m), roll, pitch, yaw
/// (rad), qw, qx, qy, qz.
fn pose(t: &ToolPose, k: usize) -> f64 {
    match k {
        0..3 => t.position[k],
        3..6 => t.rpy[k - 3],
        _ => t.quaternion[k - 6],
    }
}

/// Dependencies of cylinder `j`'s (joint number) outputs on its pins and the joint's `q0`.
fn pins_and_q0(j: usize) -> Vec<String> {
    let mut d: Vec<String> =
        ["base", "rod"].iter().flat_map(|p| ["x", "y", "z"].map(|a| format!("cyl{j}.{p}.{a}"))).collect();
    d.push(format!("q0[{j}]"));
    d
}

pub(crate) fn declare(v: &mut Declarations<Plant>) {
    v.time();
    // Inputs.
    v.reals("tau", N, "joint torque or hydraulic motor torque (joint {i})", field!(inputs.tau))
        .vr(10)
        .input()
        .unit("N.m");
    let f = "cylinder force, > 0 pushes the pins apart; acts on the joint as F dL/dq (joint {i})";
    v.reals("cyl{i}.F", NCYL, f, field!(inputs.cylinder_force)).vr(20).first(2).input().unit("N");
    v.reals("tau_ext", N, "external disturbance torque (joint {i})", field!(inputs.tau_ext)).vr(30).input().unit("N.m");

    // Outputs: q, dq and tau_f stored, the others computed when read.
    // Outputs and, in Model Exchange, the continuous states (q, dq) and their derivatives:
    // der(q) = dq, der(dq) = ddq. An output's dependencies are on the inputs (Co-Simulation)
    // and the states (Model Exchange, where a state output is its state).
    v.reals("q", N, "joint angle (joint {i})", field!(state.q))
        .vr(100)
        .output()
        .unit("rad")
        .depends_on_each(|i| vec![format!("q[{i}]")])
        .initial_depends_on_each(|i| vec![format!("q0[{i}]")]);
    v.reals("dq", N, "joint velocity (joint {i})", field!(state.dq))
        .output()
        .vr(110)
        .unit("rad/s")
        .derivative_of("q")
        .depends_on_each(|i| vec![format!("dq[{i}]")])
        .initial_depends_on_each(|i| vec![format!("dq0[{i}]")]);
    // ddq = D(q)^-1 (tau + tau_ext + F dL/dq(q) - Ff(dq) + tau_stop(q, dq) - H(q, dq) dq - G(q)):
    // D^-1 is full, so every element on every state and input (the parameters are not knowns).
    let ddq = "joint acceleration at the current state and inputs (direct feedthrough) (joint {i})";
    v.reals("ddq", N, ddq, |at| at.computed(|p: &mut Plant, i| Ok(p.acceleration()?[i])))
        .vr(120)
        .output()
        .unit("rad/s2")
        .derivative_of("dq")
        .depends_on(&["q", "dq", "tau", "cyl{i}.F", "tau_ext"]);
    let tau_f =
        "friction torque Ff(dq) of Eq. 47, subtracted from the applied torque (0 if friction_on = false) (joint {i})";
    v.reals("tau_f", N, tau_f, field!(tau_f))
        .vr(130)
        .output()
        .unit("N.m")
        .depends_on_each(|i| vec![format!("dq[{i}]")])
        .initial_depends_on_each(|i| {
            let mut d = vec![format!("dq0[{i}]"), "friction_on".into()];
            d.extend((1..=3).flat_map(|k| [format!("friction.a{k}[{i}]"), format!("friction.b{k}[{i}]")]));
            d
        });
    v.reals("cyl{i}.L", NCYL, "cylinder pin-to-pin length L (joint {i})", |at| {
        at.computed(|p: &mut Plant, k| Ok(p.outputs()?.cylinders[k].length))
    })
    .vr(140)
    .first(2)
    .output()
    .unit("m")
    .min(0.0)
    .depends_on_each(|j| vec![format!("q[{j}]")])
    .initial_depends_on_each(pins_and_q0);
    v.reals("cyl{i}.v", NCYL, "cylinder extension rate dL/dt (joint {i})", |at| {
        at.computed(|p: &mut Plant, k| Ok(p.outputs()?.cylinders[k].velocity))
    })
    .vr(150)
    .first(2)
    .output()
    .unit("m/s")
    .depends_on_each(|j| vec![format!("q[{j}]"), format!("dq[{j}]")])
    .initial_depends_on_each(|j| [pins_and_q0(j), vec![format!("dq0[{j}]")]].concat());
    let arm = "cylinder moment arm dL/dq (m per rad = N.m per N) (joint {i})";
    v.reals("cyl{i}.arm", NCYL, arm, |at| at.computed(|p: &mut Plant, k| Ok(p.outputs()?.cylinders[k].arm)))
        .vr(160)
        .first(2)
        .output()
        .unit("m")
        .depends_on_each(|j| vec![format!("q[{j}]")])
        .initial_depends_on_each(pins_and_q0);
    let ee = [
        ("x", "m", "tool (frame {7}) origin x in the base frame {0}"),
        ("y", "m", "tool origin y in {0}"),
        ("z", "m", "tool origin z in {0}"),
        ("roll", "rad", "tool orientation roll: R_07 = RotZ(yaw) RotY(pitch) RotX(roll) (rotations about the fixed axes X, then Y, then Z)"),
        ("pitch", "rad", "tool orientation pitch, in [-pi/2, pi/2]"),
        ("yaw", "rad", "tool orientation yaw (at pitch = +-pi/2 roll is 0 and yaw carries the rotation)"),
        ("qw", "1", "tool orientation unit quaternion of R_07, scalar part"),
        ("qx", "1", "tool orientation unit quaternion, x part"),
        ("qy", "1", "tool orientation unit quaternion, y part"),
        ("qz", "1", "tool orientation unit quaternion, z part"),
    ];
    for (k, (name, unit, description)) in ee.into_iter().enumerate() {
        v.real(&format!("ee.{name}"), description, move |at| {
            at.computed(move |p: &mut Plant, _| Ok(pose(&p.outputs()?.tool, k)))
        })
        .vr(170 + k as u32)
        .output()
        .unit(unit)
        .depends_on(&["q"])
        .initial_depends_on(&["q0"]);
    }
    let energy = "total mechanical energy: kinetic + gravitational (zero at z0 = 0) + end-stop springs";
    v.real("energy", energy, |at| at.computed(|p: &mut Plant, _| Ok(p.outputs()?.energy)))
        .output()
        .unit("J")
        .depends_on(&["q", "dq"]);
    let stop = "joint {i} is beyond an end stop (end_stops_on and q outside [stop.q_min, stop.q_max])";
    v.booleans("stop_active", N, stop, |at| {
        at.computed(|p: &mut Plant, i| {
            let on = p.cfg.end_stops_on;
            Ok(p.outputs()?.beyond_stops[i] && on)
        })
    })
    .vr(190)
    .output()
    .depends_on_each(|i| vec![format!("q[{i}]")])
    .initial_depends_on_each(|i| {
        vec![format!("q0[{i}]"), "end_stops_on".into(), format!("stop.q_min[{i}]"), format!("stop.q_max[{i}]")]
    });

    // Parameters: the initial state is fixed, everything else tunable (takes effect at the next step).
    v.reals("q0", N, "initial joint angle (default: waypoint 1, Table 5) (joint {i})", field!(q0))
        .vr(200)
        .parameter()
        .unit("rad");
    v.reals("dq0", N, "initial joint velocity (joint {i})", field!(dq0)).vr(210).parameter().unit("rad/s");
    v.real("g", "gravitational acceleration, acting along -Z0", field!(model.gravity))
        .vr(220)
        .tunable()
        .unit("m/s2")
        .min(0.0);
    let payload = "payload point mass at the origin of frame {7} (model uncertainty)";
    v.real("payload_mass", payload, field!(payload_mass)).tunable().unit("kg").min(0.0);
    let scale = "factor on every link mass and inertia (model uncertainty)";
    v.real("mass_scale", scale, field!(mass_scale)).tunable().unit("1").min(1e-3).max(1e3);
    let h_max = "largest internal step of the RKN4 integrator (Runge-Kutta-Nystrom, 4th order): each doStep of size h is cut into ceil(h / h_max) equal slots, each one RKN4 step while no joint is beyond an end stop";
    v.real("h_max", h_max, field!(cfg.h_max)).tunable().unit("s").min(1e-7).max(0.1);
    let h_contact = "largest internal RKN4 step where an end stop acts: a slot in which a joint is beyond a stop (at an RKN4 stage or its end) is redone with ceil(slot / h_contact) equal sub-steps; >= h_max: no refinement";
    v.real("h_contact", h_contact, field!(cfg.h_contact)).tunable().unit("s").min(1e-7).max(0.1);
    let max_substeps = "most RKN4 sub-steps one doStep may take, counted as if an end stop acted in every slot (ceil(h / h_max) ceil(slot / h_contact)); a longer doStep returns fmi2Error at once, the state unchanged (default 10^7, about a minute of computing)";
    v.integer("max_substeps", max_substeps, field!(max_substeps)).tunable().min(1);
    let dq_bound = "physical range of the joint rates, every joint: a doStep whose sub-step reaches |dq| > dq_bound (or, with end stops on, a joint more than 1 rad beyond its stop, or a non-finite value) returns fmi2Error with the state of the step's start kept";
    v.real("dq_bound", dq_bound, field!(cfg.dq_bound)).tunable().unit("rad/s").min(1.0);
    v.boolean("friction_on", "joint friction of Eq. 47 on", field!(cfg.friction_on)).vr(230).tunable();
    let stops = "mechanical end stops (spring-dampers beyond stop.q_min / stop.q_max) on";
    v.boolean("end_stops_on", stops, field!(cfg.end_stops_on)).tunable();
    let fa = [
        ("a1", "N.m", "friction a1 of Eq. 47 (Table 7), amplitude of a1 (tanh(b1 dq) - tanh(b2 dq)) (joint {i})"),
        ("a2", "N.m", "friction a2 of Eq. 47, amplitude of a2 tanh(b3 dq) (joint {i})"),
        ("a3", "N.m.s/rad", "friction a3 of Eq. 47, viscous coefficient of a3 dq (joint {i})"),
    ];
    for (k, (name, unit, description)) in fa.into_iter().enumerate() {
        v.reals(&format!("friction.{name}"), N, description, place!(|p, i| p.model.friction.a[i][k]))
            .vr(300 + 10 * k as u32)
            .tunable()
            .unit(unit)
            .min(0.0);
    }
    for k in 0..3 {
        let description = format!("friction b{} of Eq. 47 (Table 8) (joint {{i}})", k + 1);
        v.reals(&format!("friction.b{}", k + 1), N, &description, place!(|p, i| p.model.friction.b[i][k]))
            .vr(330 + 10 * k as u32)
            .tunable()
            .unit("s/rad")
            .min(0.0);
    }
    let k = "end-stop stiffness k (default D_ii w^2 with w = 100 rad/s) (joint {i})";
    v.reals("stop.k", N, k, field!(cfg.stop_stiffness)).vr(400).tunable().unit("N.m/rad").min(0.0);
    let c = "end-stop damping c (default 2 zeta D_ii w with zeta = 1) (joint {i})";
    v.reals("stop.c", N, c, field!(cfg.stop_damping)).vr(410).tunable().unit("N.m.s/rad").min(0.0);
    let lo = "lower end-stop position (default: Table 2 range) (joint {i})";
    v.reals("stop.q_min", N, lo, field!(model.limits.q_min)).vr(420).tunable().unit("rad");
    let hi = "upper end-stop position (default: Table 2 range) (joint {i})";
    v.reals("stop.q_max", N, hi, field!(model.limits.q_max)).vr(430).tunable().unit("rad");
    for k in 0..NCYL {
        let (j, vr) = (k + 2, 500 + 10 * k as u32);
        for (c, axis) in ["x", "y", "z"].into_iter().enumerate() {
            let d = format!("cylinder base pin A, {axis} coordinate in frame {{{}}}", k + 1);
            v.real(&format!("cyl{j}.base.{axis}"), &d, field!(model.cylinders[k].base[c]))
                .vr(vr + c as u32)
                .tunable()
                .unit("m");
        }
        for (c, axis) in ["x", "y", "z"].into_iter().enumerate() {
            let d = format!("cylinder rod pin B, {axis} coordinate in frame {{{j}}}");
            v.real(&format!("cyl{j}.rod.{axis}"), &d, field!(model.cylinders[k].rod[c])).tunable().unit("m");
        }
    }
    let warn = "a joint entering an end stop makes that fmi2DoStep return fmi2Warning (logStatusWarning); false: fmi2OK, the contact logged as logEvents (a strict master, which stops at any status above fmi2OK, runs through)";
    v.boolean("stop_warning", warn, field!(stop_warning)).vr(240).tunable();
}
