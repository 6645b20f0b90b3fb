//! `nullspace convert MODEL`: writes the model in our TOML format.

use crate::model_args::ModelArgs;
use crate::{Failure, Outcome, emit};

/// Arguments of `convert`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace convert builtin:panda --lock panda_finger_joint1,panda_finger_joint2\n  nullspace convert builtin:rp-line --param k=1.0 --out rp_line_k1.toml"
)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Write to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
}

pub fn run(args: Args) -> Outcome {
    let model = args.model.load().map_err(Failure::input)?;
    let text = nullspace::io::toml::model_to_string(&model)?;
    match &args.out {
        Some(path) => {
            crate::write_file(path, &text).map_err(Failure::output)?;
            emit(&format!("wrote {}\n", path.display()))
        }
        None => emit(&text),
    }
}
