//! `hydroarm package`. STUB (to be written).

#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("hydroarm package is not implemented yet")
}
