//! `hydroarm`: the project's command-line tool.
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "hydroarm", version, about = "7-DOF hydraulic manipulator and its AFSMC controller as FMI 2.0 FMUs")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The main job: model facts, inverse-dynamics figures (FMUs and co-simulation to come).
    Demo,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Demo => {
            let m = hydroarm_model::Model::paper();
            println!("hydroarm: {} links, total mass {:.3} kg", m.links.len(), m.links.iter().map(|l| l.mass).sum::<f64>());
        }
    }
    Ok(())
}
