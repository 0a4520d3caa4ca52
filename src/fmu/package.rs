//! Writing the FMU archive: the description, the binary found beside `mbdc`, the model's
//! files and the settings under `resources/`.

use super::{description, variables, Settings, SETTINGS_FILE};
use crate::analysis::{start, Compiled};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::sema::hir::AnalysisKind;
use crate::source::Origin;
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The environment variable that names the FMU binary to package (a built `mbdc-fmi`
/// library), instead of the one beside the `mbdc` executable.
pub const BINARY_ENV: &str = "MBDC_FMI_LIB";

/// The operating system of the FMI platform tuple (`x86_64-linux`), the file name of the
/// library cargo builds and its extension.
#[cfg(target_os = "macos")]
const PLATFORM: (&str, &str, &str) = ("darwin", "libmbdc_fmi.dylib", "dylib");
#[cfg(target_os = "windows")]
const PLATFORM: (&str, &str, &str) = ("windows", "mbdc_fmi.dll", "dll");
#[cfg(not(any(target_os = "macos", target_os = "windows")))]
const PLATFORM: (&str, &str, &str) = ("linux", "libmbdc_fmi.so", "so");

/// The FMU binary: `$MBDC_FMI_LIB`, or the library beside the running executable (cargo
/// builds both into the same target directory); E0707 when it is not there.
pub fn binary_path() -> Result<PathBuf, Diagnostic> {
    let path = match std::env::var_os(BINARY_ENV) {
        Some(p) => PathBuf::from(p),
        None => {
            let exe = std::env::current_exe().map_err(|e| missing(Path::new(PLATFORM.1), &e.to_string()))?;
            exe.parent().unwrap_or(Path::new(".")).join(PLATFORM.1)
        }
    };
    if !path.is_file() {
        return Err(missing(&path, "no such file"));
    }
    Ok(path)
}

/// E0707 for a binary that is not at `path`.
fn missing(path: &Path, why: &str) -> Diagnostic {
    Diagnostic::error(Code::FmuBinaryMissing, format!("the FMU binary `{}` is missing: {why}", path.display()))
        .note("an FMU carries the compiled FMI library of mbdc (the `mbdc-fmi` crate), which `mbdc fmu` copies from beside the `mbdc` executable")
        .hint(format!("build it with the same profile as mbdc (`cargo build -p mbdc-fmi`, with `--release` for a release mbdc), or name a built one in ${BINARY_ENV}"))
}

/// E0701 for an FMU file that cannot be written.
fn cannot_write(out: &Path, e: &dyn std::fmt::Display) -> Diagnostics {
    crate::analysis::one(
        Diagnostic::error(Code::OutputWriteFailed, format!("cannot write the FMU `{}`: {e}", out.display()))
            .hint("choose another path with `-o FILE.fmu`, or remove what stands in the way"),
    )
}

/// The model's files: every source file read from disk, and the data files (tables, decks)
/// their string literals name, as (absolute path, contents).
fn model_files(c: &Compiled) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for i in 0..c.sources.len() {
        let f = c.sources.get(crate::source::FileId(i as u32));
        let Origin::Disk(path) = &f.origin else { continue };
        if out.iter().any(|(p, _)| p == path) {
            continue;
        }
        out.push((path.clone(), f.text.clone().into_bytes()));
        let base = path.parent().unwrap_or(Path::new("."));
        for literal in f.text.split('"').skip(1).step_by(2) {
            if literal.is_empty() || literal.contains('\n') {
                continue;
            }
            let data = base.join(literal);
            let Ok(canon) = data.canonicalize() else { continue };
            if canon.is_file() && !out.iter().any(|(p, _)| *p == canon) {
                if let Ok(bytes) = crate::source::read_input_file(&canon) {
                    out.push((canon, bytes));
                }
            }
        }
    }
    out
}

/// The deepest directory holding every path.
fn common_dir(paths: &[&Path]) -> PathBuf {
    let mut dir = paths.first().and_then(|p| p.parent()).map(Path::to_path_buf).unwrap_or_default();
    for p in paths {
        while !p.starts_with(&dir) {
            if !dir.pop() {
                break;
            }
        }
    }
    dir
}

/// The names an archive gives to the model's files (`/`-separated under `resources/model/`).
fn archive_names(files: &[(PathBuf, Vec<u8>)]) -> Vec<String> {
    let paths: Vec<&Path> = files.iter().map(|(p, _)| p.as_path()).collect();
    let root = common_dir(&paths);
    paths
        .iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).unwrap_or(p);
            rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect::<Vec<_>>().join("/")
        })
        .collect()
}

/// Checks that the model compiles from the files packaged (nothing it reads is left out):
/// they are written to a temporary directory and loaded from there.
fn check_packaged(files: &[(PathBuf, Vec<u8>)], names: &[String], settings: &Settings) -> Result<(), Diagnostics> {
    let dir = std::env::temp_dir().join(format!("mbdc-fmu-check-{}", std::process::id()));
    let result = (|| {
        for ((_, bytes), name) in files.iter().zip(names) {
            let path = dir.join(name);
            std::fs::create_dir_all(path.parent().unwrap_or(&dir))?;
            std::fs::write(&path, bytes)?;
        }
        Ok::<_, std::io::Error>(crate::driver::load_for(&dir.join(&settings.file), &settings.sets, Some(&settings.analysis)))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    match result {
        Ok(Ok(_)) => Ok(()),
        Ok(Err(failed)) => {
            let first = failed.diags.list.iter().find(|d| d.is_error()).map_or_else(String::new, |d| d.message.clone());
            Err(crate::analysis::one(
                Diagnostic::error(Code::FmuUnsupported, "the model does not compile from the files an FMU would carry".to_string())
                    .note(format!("from the packaged copy: {first}"))
                    .note("an FMU carries the model's source files and the data files named in string literals of their text")
                    .hint("name every data file the model reads with a literal path relative to the file that reads it"),
            ))
        }
        Err(e) => Err(crate::analysis::one(Diagnostic::error(
            Code::OutputWriteFailed,
            format!("cannot check the FMU's files in `{}`: {e}", dir.display()),
        ))),
    }
}

/// A C identifier made of a name (`modelIdentifier` names the binary in the archive).
fn identifier(name: &str) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    s
}

/// Writes the FMU of analysis `i` of `c` (compiled with `sets`) to `out`, with the binary at
/// `binary` and the back end `backend` (`interp` or `cranelift`). The variables of the FMU.
pub fn write(
    c: &Compiled,
    i: usize,
    sets: &[(String, String)],
    backend: &str,
    binary: &Path,
    out: &Path,
) -> Result<Vec<variables::Variable>, Diagnostics> {
    if let Some(d) = super::exportable(c, i) {
        return Err(crate::analysis::one(d));
    }
    let a = &c.program.analyses[i];
    let AnalysisKind::Simulate(sim) = &a.kind else { return Err(crate::analysis::one(super::not_a_simulation(c, i))) };
    let b = start::built(c, a)?;
    let vars = variables::of(c, i, b)?;
    let files = model_files(c);
    let names = archive_names(&files);
    let root = c.sources.get(c.root);
    let Origin::Disk(root_path) = &root.origin else {
        return Err(crate::analysis::one(Diagnostic::error(Code::FmuUnsupported, "an FMU is made of a model file on disk")));
    };
    let file = files.iter().position(|(p, _)| p == root_path).map(|k| names[k].clone()).unwrap_or_default();
    let mut hash = Sha256::new();
    for ((_, bytes), name) in files.iter().zip(&names) {
        hash.update(name.as_bytes());
        hash.update(bytes);
    }
    hash.update(format!("{}\0{backend}\0{sets:?}", a.name).as_bytes());
    let digest: String = hash.finalize().iter().map(|b| format!("{b:02x}")).collect();
    let token = format!("{{{digest}}}");
    let settings = Settings { file, analysis: a.name.clone(), backend: backend.to_string(), sets: sets.to_vec(), token: token.clone() };
    check_packaged(&files, &names, &settings)?;
    let hm = &c.program.models[a.model];
    let model_identifier = identifier(&a.name);
    let header = description::Header {
        model_name: &hm.name,
        model_identifier: &model_identifier,
        token: &token,
        description: &format!("simulate analysis `{}` of `{}`, exported by mbdc", a.name, c.file_name()),
        sim,
    };
    let xml = description::xml(&header, &vars);
    let lib = std::fs::read(binary).map_err(|e| crate::analysis::one(missing(binary, &e.to_string())))?;
    let settings_json = serde_json::to_string_pretty(&settings).map_err(|e| cannot_write(out, &e))?;
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (format!("binaries/{}-{}/{model_identifier}.{}", std::env::consts::ARCH, PLATFORM.0, PLATFORM.2), lib),
        (format!("resources/{SETTINGS_FILE}"), settings_json.into_bytes()),
    ];
    entries.extend(files.into_iter().zip(names).map(|((_, bytes), name)| (format!("resources/model/{name}"), bytes)));
    write_zip(out, &entries).map_err(|e| cannot_write(out, &e))?;
    Ok(vars)
}

/// Writes the archive under a temporary name beside `out`, then renames it: no partial FMU
/// is left under the name asked for.
fn write_zip(out: &Path, entries: &[(String, Vec<u8>)]) -> std::io::Result<()> {
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "model.fmu".into());
    let tmp = out.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut zip = zip::ZipWriter::new(file);
        let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated).unix_permissions(0o644);
        for (name, bytes) in entries {
            zip.start_file(name.as_str(), options).map_err(std::io::Error::other)?;
            zip.write_all(bytes)?;
        }
        let file = zip.finish().map_err(std::io::Error::other)?;
        file.sync_all()?;
        std::fs::rename(&tmp, out)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
