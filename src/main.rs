use std::process::ExitCode;

use clap::Parser;
use shadelab::app::ScreenshotRequest;
use shadelab::cli::{self, Cli, Command};

/// A command that draws nothing on screen needs no window system, but
/// Mesa's Vulkan device-select layer looks for a Wayland compositor to pick
/// the default GPU from (wgpu enables the surface extensions whatever the
/// use), and where `XDG_RUNTIME_DIR` is unset (cron, CI, ssh, containers)
/// libwayland prints an error line for it twice. Without a display the layer
/// has nothing to choose by; wgpu picks the adapter (`WGPU_ADAPTER_NAME`).
/// A user who steers the layer keeps it.
#[allow(unsafe_code)]
fn leave_out_display_probes() {
    let steered = ["NODEVICE_SELECT", "MESA_VK_DEVICE_SELECT", "DRI_PRIME"]
        .iter()
        .any(|name| std::env::var_os(name).is_some());
    if !steered {
        // SAFETY: called from `main` before any thread is started, so no
        // other code reads or writes the environment meanwhile.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

fn main() -> ExitCode {
    // wgpu's GL backend logs failed EGL probes as errors; they are not ours.
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,wgpu_hal::gles=off,egui_wgpu=error"),
    )
    .init();
    let cli = Cli::parse();
    if cli.command.is_some() {
        leave_out_display_probes();
    }
    let result = match &cli.command {
        Some(Command::Render(args)) => cli::render(args)
            .map(|line| println!("{line}"))
            .map_err(|e| e.to_string()),
        Some(Command::Presets) => {
            print!("{}", cli::presets_listing());
            Ok(())
        }
        Some(Command::Bench {
            quick,
            global,
            radiosity,
            local,
            efficiency,
            baseline,
            out,
        }) => if *efficiency {
            shadelab::bench::efficiency::run(*quick, baseline.as_deref(), out)
        } else if *global {
            shadelab::bench::global::run(*quick, out)
        } else if *radiosity {
            shadelab::bench::run_radiosity(*quick, out)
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
                method: cli.method.map(Into::into),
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
