//! `hydroarm demo`: the README's main job.

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    let m = hydroarm_model::Model::paper();
    println!("hydroarm: {} links, total mass {:.3} kg", m.links.len(), m.links.iter().map(|l| l.mass).sum::<f64>());
    Ok(())
}
