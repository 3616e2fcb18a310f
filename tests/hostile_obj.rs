//! `load_obj` against hostile and broken files (`tests/data/hostile/`, plus
//! generated ones) and against the real models in `../shared/models/`. Every
//! case must end in an exact error or an exact cleaned mesh, never a panic.

use std::fmt::Debug;
use std::fs;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use glam::Vec3;
use shadelab::mesh::{Mesh, ObjError, load_obj};

const HOSTILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/hostile");
const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/");

fn hostile(name: &str) -> PathBuf {
    Path::new(HOSTILE).join(name)
}

/// Runs one case, so that a panic (in the loader or in the checks) fails the
/// test with the case's name.
fn case(name: &str, body: impl FnOnce()) {
    if let Err(payload) = panic::catch_unwind(AssertUnwindSafe(body)) {
        let message = payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        panic!("case `{name}` failed: {message}");
    }
}

/// Checks that loading failed with exactly `path[:line]: message`.
fn assert_error<T: Debug>(
    result: Result<T, ObjError>,
    path: &Path,
    line: Option<usize>,
    message: &str,
) {
    let error = result.expect_err("the load should fail");
    assert_eq!(error.line(), line, "{error}");
    let location = match line {
        Some(line) => format!("{}:{line}", path.display()),
        None => path.display().to_string(),
    };
    assert_eq!(error.to_string(), format!("{location}: {message}"));
}

fn messages(warnings: &[ObjError]) -> Vec<String> {
    warnings.iter().map(ToString::to_string).collect()
}

/// Every vertex that a triangle uses has a finite unit normal.
fn assert_unit_normals(mesh: &Mesh) {
    for &i in mesh.triangles.iter().flatten() {
        let n = mesh.normals[i as usize];
        assert!(
            n.is_finite() && (n.length() - 1.0).abs() < 1e-4,
            "vertex {i}: normal {n}"
        );
    }
}

fn error_cases(cases: &[(&str, Option<usize>, &str)]) {
    for &(name, line, message) in cases {
        case(name, || {
            let path = hostile(name);
            assert_error(load_obj(&path), &path, line, message);
        });
    }
}

#[test]
fn non_finite_coordinates_name_their_line() {
    error_cases(&[
        ("nan.obj", Some(4), "vertex position is not a finite number"),
        ("inf.obj", Some(5), "vertex position is not a finite number"),
    ]);
}

#[test]
fn bad_indices_name_their_line() {
    error_cases(&[
        (
            "out_of_range.obj",
            Some(6),
            "vertex index 5 is out of range: 4 declared so far",
        ),
        (
            "zero_index.obj",
            Some(4),
            "vertex index 0 is invalid (indices start at 1)",
        ),
        (
            "negative_invalid.obj",
            Some(5),
            "vertex index -4 is out of range: 3 declared so far",
        ),
        (
            "forward_reference.obj",
            Some(2),
            "vertex index 2 is out of range: 1 declared so far",
        ),
        (
            "mixed_colors.obj",
            Some(2),
            "some vertices have a color and others do not",
        ),
    ]);
}

#[test]
fn files_without_faces_are_errors() {
    error_cases(&[
        ("empty.obj", None, "the file is empty"),
        ("lines_points_only.obj", None, "the file has no faces"),
        (
            "all_degenerate.obj",
            None,
            "every triangle is degenerate (zero area): 1 dropped",
        ),
    ]);
}

#[test]
fn what_is_not_a_readable_file_is_an_error() {
    case("directory", || {
        let path = Path::new(HOSTILE);
        assert_error(load_obj(path), path, None, "it is a directory, not a file");
    });
    case("missing", || {
        let path = hostile("no_such_file.obj");
        assert_error(load_obj(&path), &path, None, "no such file");
    });
    #[cfg(unix)]
    case("/dev/zero", || {
        let path = Path::new("/dev/zero");
        assert_error(load_obj(path), path, None, "not a regular file");
    });
    case("too large", || {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("huge.obj");
        // Sparse: it takes no disk space, and is refused before it is read.
        fs::File::create(&path)
            .and_then(|f| f.set_len((256 << 20) + 1))
            .expect("sparse file");
        assert_error(
            load_obj(&path),
            &path,
            None,
            "the file is over the 256 MiB limit",
        );
    });
}

#[test]
fn binary_garbage_is_an_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    case("garbage after two good lines", || {
        let path = dir.path().join("garbage.obj");
        let mut bytes = b"v 0 0 0\nv 1 0 0\n".to_vec();
        bytes.extend([0xC0, 0x80, 0xFF, 0x00, b'\n', b'f']);
        fs::write(&path, bytes).expect("write");
        assert_error(
            load_obj(&path),
            &path,
            Some(3),
            "not UTF-8 text (a binary file?)",
        );
    });
    case("random bytes", || {
        let path = dir.path().join("random.obj");
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let bytes: Vec<u8> = (0..65_536)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state.to_le_bytes()[0]
            })
            .collect();
        let valid = std::str::from_utf8(&bytes)
            .expect_err("random bytes are not UTF-8")
            .valid_up_to();
        let line = bytes[..valid].iter().filter(|&&b| b == b'\n').count() + 1;
        fs::write(&path, bytes).expect("write");
        assert_error(
            load_obj(&path),
            &path,
            Some(line),
            "not UTF-8 text (a binary file?)",
        );
    });
}

#[test]
fn material_libraries_stay_in_the_model_folder() {
    let one_triangle_with_warning = |name: &str, warning: String| {
        case(name, || {
            let loaded = load_obj(&hostile(name)).expect("the mesh still loads");
            assert_eq!(loaded.mesh.triangle_count(), 1);
            assert_eq!(loaded.materials, vec![]);
            assert_eq!(messages(&loaded.warnings), vec![warning]);
        });
    };
    one_triangle_with_warning(
        "short_kd.obj",
        format!(
            "{}:3: `Kd` needs 3 finite numbers",
            hostile("short_kd.mtl").display()
        ),
    );
    let rejected = |name: &str, line: usize, library: &str, reason: &str| {
        format!(
            "{}:{line}: material library `{library}` ignored: {reason}",
            hostile(name).display()
        )
    };
    one_triangle_with_warning(
        "mtllib_dev_zero.obj",
        rejected(
            "mtllib_dev_zero.obj",
            2,
            "/dev/zero",
            "absolute paths are not followed",
        ),
    );
    one_triangle_with_warning(
        "mtllib_passwd.obj",
        rejected(
            "mtllib_passwd.obj",
            4,
            "/etc/passwd",
            "absolute paths are not followed",
        ),
    );
    one_triangle_with_warning(
        "sub/parent_dir.obj",
        rejected(
            "sub/parent_dir.obj",
            1,
            "../outside.mtl",
            "`..` is not followed",
        ),
    );
    one_triangle_with_warning(
        "missing_mtl.obj",
        format!("{}: no such file", hostile("no_such_library.mtl").display()),
    );
    case("good_material.obj", || {
        let loaded = load_obj(&hostile("good_material.obj")).expect("loads");
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        assert_eq!(loaded.materials.len(), 1);
        let red = &loaded.materials[0];
        assert_eq!(red.name, "red");
        assert_eq!(red.ambient, Some(Vec3::new(0.1, 0.0, 0.0)));
        assert_eq!(red.diffuse, Some(Vec3::new(0.8, 0.1, 0.1)));
        assert_eq!(red.specular, Some(Vec3::splat(0.5)));
        assert_eq!(red.emissive, Some(Vec3::ZERO));
        assert_eq!(red.shininess, Some(32.0));
    });
}

#[cfg(unix)]
#[test]
fn symbolic_links_out_of_the_folder_are_not_followed() {
    case("symlinks", || {
        let dir = tempfile::tempdir().expect("tempdir");
        let model = dir.path().join("model");
        fs::create_dir(&model).expect("mkdir");
        fs::copy(hostile("outside.mtl"), dir.path().join("outside.mtl")).expect("copy");
        std::os::unix::fs::symlink("../outside.mtl", model.join("escape.mtl")).expect("link");
        std::os::unix::fs::symlink("/dev/zero", model.join("zero.mtl")).expect("link");
        let path = model.join("model.obj");
        fs::write(
            &path,
            "mtllib escape.mtl\nmtllib zero.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .expect("write");
        let loaded = load_obj(&path).expect("the mesh still loads");
        assert_eq!(loaded.materials, vec![]);
        let reason = "ignored: it leads out of the model's folder";
        assert_eq!(
            messages(&loaded.warnings),
            [(1, "escape.mtl"), (2, "zero.mtl")].map(|(line, name)| format!(
                "{}:{line}: material library `{name}` {reason}",
                path.display()
            ))
        );
    });
}

#[test]
fn missing_normals_are_generated_pointing_outward() {
    case("tetrahedron.obj", || {
        let loaded = load_obj(&hostile("tetrahedron.obj")).expect("loads");
        let mesh = &loaded.mesh;
        assert_eq!(mesh.triangle_count(), 4);
        assert_eq!(loaded.object_names, ["tetrahedron"]);
        assert_unit_normals(mesh);
        // Its faces meet at 109.5°, past the default crease angle: flat.
        for corner in mesh.corners() {
            assert!(
                (corner.normal - corner.face_normal).length() < 1e-6,
                "{corner:?}"
            );
        }
        // Smoothed everywhere, centered on the origin and regular: each
        // normal points along its vertex.
        let smooth = mesh.with_crease_normals(180.0);
        for (p, n) in smooth.positions.iter().zip(&smooth.normals) {
            assert!(n.dot(p.normalize()) > 0.9999, "vertex {p}: normal {n}");
        }
        for tri in &mesh.triangles {
            let centroid = tri
                .iter()
                .map(|&i| mesh.positions[i as usize])
                .sum::<Vec3>();
            assert!(mesh.face_normal(*tri).dot(centroid) > 0.0, "{tri:?}");
        }
    });
    case("partial_normals.obj", || {
        let path = hostile("partial_normals.obj");
        let loaded = load_obj(&path).expect("loads");
        assert_eq!(loaded.mesh.triangle_count(), 2);
        assert_eq!(loaded.object_names, ["with_normals", "without_normals"]);
        assert_eq!(
            messages(&loaded.warnings),
            [format!(
                "{}: some faces have no normals, so smooth normals were generated for the whole model",
                path.display()
            )]
        );
        assert!(loaded.mesh.normals.iter().all(|&n| n == Vec3::Z));
    });
}

#[test]
fn odd_but_valid_files_load_cleaned() {
    let triangles = |name: &str, expected: usize| {
        let loaded = load_obj(&hostile(name)).expect("loads");
        assert_eq!(loaded.mesh.triangle_count(), expected);
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        assert_unit_normals(&loaded.mesh);
        loaded
    };
    case("negative_valid.obj", || {
        let loaded = triangles("negative_valid.obj", 3);
        assert_eq!(loaded.object_names, ["first", "second"]);
        assert_eq!(loaded.mesh.positions.len(), 7);
    });
    case("short_faces.obj", || {
        let loaded = triangles("short_faces.obj", 1);
        assert_eq!((loaded.skipped_points, loaded.skipped_lines), (1, 1));
    });
    case("polyline.obj", || {
        let loaded = triangles("polyline.obj", 1);
        assert_eq!((loaded.skipped_points, loaded.skipped_lines), (0, 1));
    });
    case("degenerate.obj", || {
        let loaded = triangles("degenerate.obj", 2);
        assert_eq!(loaded.mesh.dropped_degenerate, 2);
    });
    case("colors.obj", || {
        let loaded = triangles("colors.obj", 1);
        assert_eq!(loaded.mesh.colors, Some(vec![Vec3::X, Vec3::Y, Vec3::Z]));
    });
    case("byte order mark and CRLF", || {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("windows.obj");
        fs::write(
            &path,
            "\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",
        )
        .expect("write");
        let loaded = load_obj(&path).expect("loads");
        assert_eq!(loaded.mesh.positions.len(), 3);
        assert_eq!(loaded.mesh.triangle_count(), 1);
    });
}

#[test]
fn a_huge_polygon_is_fanned_into_triangles() {
    case("100,000-vertex face", || {
        const N: usize = 100_000;
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("huge_face.obj");
        // An apex below a row of points: every fan triangle has area 1/2.
        let mut text = String::from("v 0 -1 0\n");
        for x in 0..N - 1 {
            text.push_str(&format!("v {x} 0 0\n"));
        }
        text.push('f');
        for i in 1..=N {
            text.push_str(&format!(" {i}"));
        }
        text.push('\n');
        fs::write(&path, text).expect("write");
        let loaded = load_obj(&path).expect("loads");
        assert_eq!(loaded.mesh.triangle_count(), N - 2);
        assert_eq!(loaded.mesh.dropped_degenerate, 0);
        assert!(loaded.mesh.normals.iter().all(|&n| n == Vec3::NEG_Z));
    });
}

/// Triangles a file's `f` lines imply once fanned: `n - 2` for `n` vertices.
fn implied_triangles(text: &str) -> usize {
    text.lines()
        .filter_map(|line| line.strip_prefix("f "))
        .map(|refs| refs.split_whitespace().count().saturating_sub(2))
        .sum()
}

#[test]
fn the_real_models_load() {
    let dir = Path::new(MODELS);
    assert!(
        dir.is_dir(),
        "the shared models folder {} is missing",
        dir.display()
    );
    for name in [
        "teapot.obj",
        "suzanne.obj",
        "spot.obj",
        "fandisk.obj",
        "stanford-bunny.obj",
    ] {
        case(name, || {
            let path = dir.join(name);
            let text = fs::read_to_string(&path).expect("the model is readable");
            let loaded = load_obj(&path).expect("the model loads");
            assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
            let mesh = &loaded.mesh;
            assert_eq!(
                mesh.triangle_count() + mesh.dropped_degenerate,
                implied_triangles(&text)
            );
            assert_unit_normals(mesh);
        });
    }
}

/// A library of `count` materials named `{prefix}{i}`.
fn write_library(path: &Path, prefix: &str, count: usize) {
    let text: String = (0..count)
        .map(|i| format!("newmtl {prefix}{i}\nKd 0.5 0.5 0.5\n"))
        .collect();
    fs::write(path, text).expect("write");
}

#[cfg(unix)]
#[test]
fn material_libraries_share_one_budget_and_a_file_counts_once() {
    use shadelab::mesh::MAX_LIBRARY_MATERIALS;
    case("library budget", || {
        let dir = tempfile::tempdir().expect("tempdir");
        write_library(&dir.path().join("a.mtl"), "a", MAX_LIBRARY_MATERIALS - 1);
        write_library(&dir.path().join("b.mtl"), "b", 1);
        write_library(&dir.path().join("c.mtl"), "c", 1);
        // The same file again, by a link: nothing more to count or load.
        std::os::unix::fs::symlink("a.mtl", dir.path().join("again.mtl")).expect("link");
        let path = dir.path().join("model.obj");
        fs::write(
            &path,
            "mtllib a.mtl\nmtllib again.mtl\nmtllib b.mtl\nmtllib c.mtl\n\
             v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl b0\nf 1 2 3\n",
        )
        .expect("write");
        let loaded = load_obj(&path).expect("the mesh still loads");
        assert_eq!(loaded.materials.len(), MAX_LIBRARY_MATERIALS);
        assert_eq!(
            messages(&loaded.warnings),
            [format!(
                "{}:1: library ignored: this `newmtl` is one more than the \
                 {MAX_LIBRARY_MATERIALS} materials that the libraries of one model (or one MTL \
                 file) may hold together",
                dir.path().join("c.mtl").display()
            )]
        );
        assert_eq!(loaded.parts.len(), 1);
        assert_eq!(loaded.parts[0].material.name, "b0");
        // A part holds the vertices its faces use, not the whole model's.
        assert_eq!(loaded.parts[0].mesh.positions.len(), 3);
    });
}

#[test]
fn a_part_holds_no_vertex_of_its_dropped_degenerate_faces() {
    // Found by `cargo fuzz run obj` (minimized): the fan of `f 5 8 7 6`
    // holds the degenerate (5, 7, 6), since vertices 6 and 7 coincide, and
    // vertex 6 stayed behind in the part: 4 positions for 1 triangle.
    // The second model's `f 1 4 4` would have put (5, 5, 5) in the part's
    // bounds.
    case("degenerate faces in a part", || {
        let dir = tempfile::tempdir().expect("tempdir");
        fs::write(dir.path().join("a.mtl"), "newmtl red\n").expect("write");
        let models = [
            (
                "fuzzed.obj",
                "mtllib a.mtl\nv 0 0 5\nv 0 0 0\nv 5 0 5\nv 0 0 5\nv .5 1 0\nv 05 1 0\n\
                 v 5 1 0\nv 5 1 5\nusemtl red\nf 5 8 7 6\n",
                Vec3::new(5.0, 1.0, 5.0),
            ),
            (
                "far.obj",
                "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nusemtl red\nf 1 2 3\nf 1 4 4\n",
                Vec3::new(1.0, 1.0, 0.0),
            ),
        ];
        for (name, text, max) in models {
            let path = dir.path().join(name);
            fs::write(&path, text).expect("write");
            let loaded = load_obj(&path).expect("loads");
            assert_eq!(loaded.mesh.triangle_count(), 1, "{name}");
            assert_eq!(loaded.mesh.dropped_degenerate, 1, "{name}");
            assert_eq!(loaded.parts.len(), 1, "{name}");
            let part = &loaded.parts[0].mesh;
            assert_eq!(part.triangle_count(), 1, "{name}");
            assert_eq!(part.positions.len(), 3, "{name}");
            assert_eq!(part.dropped_degenerate, 1, "{name}");
            assert_eq!(part.bounds().1, max, "{name}");
        }
    });
}
