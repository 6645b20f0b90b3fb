//! `nullspace convert MODEL`: writes the model in our TOML format.

use crate::model_args::ModelArgs;
use crate::{Failure, Outcome, emit};

/// Arguments of `convert`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace convert builtin:panda --lock panda_finger_joint1,panda_finger_joint2"
)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
}

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    let text = nullspace::io::toml::model_to_string(&model)?;
    emit(&text)
}
