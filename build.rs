//! Compiles `schemas/vbi/*.proto` and the vendored Foxglove schemas
//! `schemas/foxglove/*.proto` with protox (pure Rust, no system `protoc`):
//! prost types go to `$OUT_DIR/vbi.rs` and `$OUT_DIR/foxglove.rs`, and the
//! encoded `FileDescriptorSet` (every file plus its imports, e.g.
//! `google/protobuf/timestamp.proto`, with source info so field comments and
//! units travel inside each recording) to `$OUT_DIR/vbi_descriptor.bin` (the
//! vbi package alone) and `$OUT_DIR/foxglove_descriptor.bin`.

use std::path::{Path, PathBuf};

const SCHEMA_ROOT: &str = "schemas";
const SCHEMA_DIR: &str = "schemas/vbi";
/// Foxglove well-known message types the 3-D scene channels use.
const FOXGLOVE_DIR: &str = "schemas/foxglove";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("cargo:rerun-if-changed=build.rs");
    // A directory here makes cargo re-run when any file below it changes.
    println!("cargo:rerun-if-changed={SCHEMA_DIR}");
    println!("cargo:rerun-if-changed={FOXGLOVE_DIR}");
    // Worktrees sharing one build dir (CARGO_BUILD_BUILD_DIR) share this
    // script's OUT_DIR: a build from another checkout (another PWD) must
    // regenerate the types from its own schemas rather than reuse these,
    // and each checkout writes below its own path (see `gen_dir`).
    println!("cargo:rerun-if-env-changed=PWD");
    let manifest_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    std::env::set_current_dir(&manifest_dir)?;
    if !Path::new(SCHEMA_DIR).is_dir() {
        // Only a checkout without the schemas gets here (e.g. a worktree of an
        // older branch sharing this target dir, whose crate includes none of
        // the generated code). A crate that does include it fails right after
        // with "couldn't read .../vbi.rs", so say why here.
        println!(
            "cargo:warning={} has no {SCHEMA_DIR}/: no protobuf types generated",
            manifest_dir.display()
        );
        return Ok(());
    }

    let out_dir = gen_dir()?;
    std::fs::create_dir_all(&out_dir)?;
    let mut fds = compile(
        &proto_files(SCHEMA_DIR)?,
        &out_dir.join("vbi_descriptor.bin"),
    )?;
    // The Foxglove set is kept apart so the vbi set stays one package.
    let foxglove = proto_files(FOXGLOVE_DIR)?;
    fds.file
        .extend(compile(&foxglove, &out_dir.join("foxglove_descriptor.bin"))?.file);

    prost_build::Config::new()
        .enable_type_names()
        .type_attribute(".vbi", "#[derive(serde::Serialize)]")
        // Sorted by name, so the encoding (hence each recording) is byte-stable.
        .btree_map([".vbi.DeckProbes.probes"])
        .field_attribute(
            ".vbi.RunSummary.status",
            "#[serde(serialize_with = \"crate::record::proto::serialize_status\")]",
        )
        .out_dir(&out_dir)
        .compile_fds(fds)?;
    Ok(())
}

/// `$OUT_DIR$CARGO_MANIFEST_DIR`, where `src/record/proto.rs` includes the
/// generated files from: one directory per checkout, so checkouts sharing a
/// build dir (hence this script's OUT_DIR) never read each other's types.
fn gen_dir() -> Result<PathBuf, Box<dyn std::error::Error>> {
    let out = std::env::var("OUT_DIR")?;
    let manifest = std::env::var("CARGO_MANIFEST_DIR")?;
    Ok(PathBuf::from(format!("{out}{manifest}")))
}

/// Compiles `files` (with their imports and source info) and writes the
/// encoded `FileDescriptorSet` to `out`.
fn compile(
    files: &[PathBuf],
    out: &Path,
) -> Result<protox::prost_reflect::prost_types::FileDescriptorSet, Box<dyn std::error::Error>> {
    let mut compiler = protox::Compiler::new([SCHEMA_ROOT])?;
    compiler
        .include_source_info(true)
        .include_imports(true)
        .open_files(files)?;
    std::fs::write(out, compiler.encode_file_descriptor_set())?;
    Ok(compiler.file_descriptor_set())
}

/// The `.proto` files of `dir`, as paths relative to [`SCHEMA_ROOT`],
/// sorted so the descriptor set, hence every recording, is byte-stable.
fn proto_files(dir: &str) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|ext| ext == "proto"))
        .map(|p| {
            p.strip_prefix(SCHEMA_ROOT)
                .map(Path::to_path_buf)
                .unwrap_or(p)
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("no .proto files in {dir}").into());
    }
    Ok(files)
}
