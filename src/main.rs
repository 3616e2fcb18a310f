use std::process::ExitCode;

use clap::Parser;
use shadelab::cli::{self, Cli, Command};

fn main() -> ExitCode {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal::gles=off"),
    )
    .init();
    match Cli::parse().command {
        Some(Command::Render(args)) => match cli::render(&args) {
            Ok(line) => {
                println!("{line}");
                ExitCode::SUCCESS
            }
            Err(error) => {
                eprintln!("shadelab: {error}");
                ExitCode::FAILURE
            }
        },
        None => {
            eprintln!(
                "shadelab: the editor window is not built yet; use `shadelab render --out FILE.png`"
            );
            ExitCode::FAILURE
        }
    }
}
