//! `hydroarm`: the project's command-line tool. Each subcommand lives in its own module.
use clap::{Parser, Subcommand};

mod batch;
mod cosim;
mod demo;
mod package;
mod perturbation;
mod plan;
mod platforms;
mod plots;
mod series;
mod simulate;
mod ssp;
mod table;

#[derive(Parser)]
#[command(name = "hydroarm", version, about = "7-DOF hydraulic manipulator and its AFSMC controller as FMI 2.0 FMUs")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The main job: package both FMUs, co-simulate the paper's scenario, print the table, plot.
    Demo(demo::Args),
    /// Build the cdylibs (linux64, win64 when possible) and write dist/*.fmu and the SSP.
    Package(package::Args),
    /// Co-simulate the two packaged FMUs through the FMI C ABI.
    Simulate(simulate::Args),
    /// Long-lived co-simulation worker: run descriptions (JSON lines) on stdin, metrics on stdout.
    Batch(batch::Args),
    /// Plan the trajectory: IK of the waypoints and the GA over segment times.
    Plan(plan::Args),
    /// Write the SSP systems (hydroarm_system.ssp, hydroarm_hydraulic.ssp) of the FMUs in a folder.
    Ssp(ssp::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().cmd {
        Cmd::Demo(a) => demo::run(a),
        Cmd::Package(a) => package::run(a),
        Cmd::Simulate(a) => simulate::run(a),
        Cmd::Plan(a) => plan::run(a),
        Cmd::Ssp(a) => ssp::run(a),
        Cmd::Batch(a) => batch::run(a),
    }
}
