//! Rebuilds Kiko, the bundled character: `cargo run --example make_character [-- --out PATH]`
//! writes `assets/characters/kiko.glb` (or PATH). The output is deterministic: running it again
//! gives the same bytes, and `tests/character.rs` fails when the committed file is stale.

mod kiko;

use std::path::PathBuf;

fn main() {
    let mut out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/characters/kiko.glb");
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => match args.next() {
                Some(p) => out = PathBuf::from(p),
                None => {
                    eprintln!("--out needs a path");
                    std::process::exit(2);
                }
            },
            other => {
                eprintln!("unknown argument {other:?}; usage: make_character [--out PATH]");
                std::process::exit(2);
            }
        }
    }
    let bytes = kiko::build_glb();
    if let Err(e) = write_atomically(&out, &bytes) {
        eprintln!("could not write {}: {e}", out.display());
        std::process::exit(1);
    }
    println!("wrote {} ({} bytes)", out.display(), bytes.len());
}

/// Writes to a temporary file next to `path`, then renames it over `path`.
fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("glb.tmp");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
