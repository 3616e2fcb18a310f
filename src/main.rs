use std::process::ExitCode;

use clap::Parser;
use shadelab::app::ScreenshotRequest;
use shadelab::cli::{self, Cli, Command};

fn main() -> ExitCode {
    // wgpu's GL backend logs failed EGL probes as errors; they are not ours.
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal::gles=off,egui_wgpu=error"),
    )
    .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Render(args)) => cli::render(args)
            .map(|line| println!("{line}"))
            .map_err(|e| e.to_string()),
        Some(Command::Bench {
            quick,
            global,
            local,
            out,
        }) => if *global {
            shadelab::bench::global::run(*quick, out)
        } else if *local {
            shadelab::bench::run(*quick, shadelab::bench::Sections::Local, out)
        } else {
            shadelab::bench::run(*quick, shadelab::bench::Sections::All, out)
        }
        .map(|report| print!("{report}")),
        None => {
            let screenshot = cli.screenshot.clone().map(|path| ScreenshotRequest {
                path,
                frames: cli.frames,
            });
            cli::run_editor(cli::EditorStart {
                preset: cli.preset.clone(),
                screenshot,
                compare: cli.compare.map(Into::into),
                method: cli.method.into(),
                probe: cli.probe,
                play: cli.play,
                heatmap: cli.heatmap,
                diagnostics: cli.diagnostics,
                show_photons: cli.show_photons,
            })
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("shadelab: {error}");
            ExitCode::FAILURE
        }
    }
}
