//! The real window under Xvfb: `shadelab --screenshot` opens the editor,
//! renders some frames, saves the window and exits.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Stops the X server when the test ends, however it ends.
struct Xvfb(Child);

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_xvfb() -> (Xvfb, String) {
    // A display number of our own, so parallel runs do not collide.
    static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    // Past any display a killed server left its lock or socket behind on:
    // a stale socket would be found before the new server listens on it.
    let free = |d: &u32| {
        !std::path::Path::new(&format!("/tmp/.X{d}-lock")).exists()
            && !std::path::Path::new(&format!("/tmp/.X11-unix/X{d}")).exists()
    };
    let number = (0..800)
        .map(|k| 100 + (std::process::id() * 4 + n + k) % 800)
        .find(free)
        .expect("a free X display number in :100 to :899");
    let display = format!(":{number}");
    let child = Command::new("Xvfb")
        .args([
            display.as_str(),
            "-screen",
            "0",
            "1400x900x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("the window test needs Xvfb (apt-get install xvfb): {e}"));
    let socket = format!("/tmp/.X11-unix/X{}", &display[1..]);
    let started = Instant::now();
    while !std::path::Path::new(&socket).exists() {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "Xvfb did not start on {display}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    (Xvfb(child), display)
}

#[test]
fn screenshot_of_the_real_window_shows_the_viewport() {
    let (_xvfb, display) = start_xvfb();
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("window.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args([
            "--screenshot",
            out.to_str().expect("utf-8"),
            "--frames",
            "8",
        ])
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the editor starts");
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the editor did not exit within 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let output = child.wait_with_output().expect("output");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(status.success(), "exit {status}: {stderr}");

    let image = image::open(&out).expect("a PNG was saved").to_rgba8();
    let (w, h) = image.dimensions();
    assert!(w >= 640 && h >= 400, "a whole window: {w}×{h}");
    let mut colors: Vec<[u8; 4]> = image.pixels().map(|p| p.0).collect();
    colors.sort_unstable();
    colors.dedup();
    assert!(colors.len() > 500, "not blank: {} colors", colors.len());
    // The viewport (right of the side panel) shows the lit plane: warm and
    // cool light make many distinct shades there.
    let mut viewport: Vec<[u8; 4]> = (h / 4..h * 3 / 4)
        .flat_map(|y| (w / 2..w - 10).map(move |x| (x, y)))
        .map(|(x, y)| image.get_pixel(x, y).0)
        .collect();
    viewport.sort_unstable();
    viewport.dedup();
    assert!(
        viewport.len() > 200,
        "the viewport shows a lit scene: {} shades",
        viewport.len()
    );
}

#[test]
fn without_an_adapter_the_editor_says_what_to_install() {
    let (_xvfb, display) = start_xvfb();
    let output = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["--screenshot", "/nonexistent/never.png", "--frames", "2"])
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .expect("the editor starts");
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("mesa-vulkan-drivers") && !stderr.contains("panicked"),
        "{stderr}"
    );
}
