//! `envmap bake-probes`: each reflection probe of a scene captured from the scene, as one
//! KTX2 a probe (the GGX chain in its mips, as `envmap bake` writes), and the scene file
//! again beside them, naming them, so that `envmap --scene DIR/scene.toml` opens the
//! baked result.
//!
//! Every static object (not those marked `moves = true`) is captured, in the scene's
//! surroundings. By default on the GPU ([`envmap_render::Renderer::capture_probe`], the
//! capture dynamic reflections draw with, the main object included): reflective objects
//! reflect the environment. `--backend cpu` traces it
//! ([`envmap_core::trace::capture::capture_probe`], the slow reference): reflections among
//! the objects followed, builtin:room as geometry, any other environment at infinity.

use crate::args::{Backend, LoadArgs};
use anyhow::{Context, Result, bail};
use clap::Args;
use envmap_core::ktx::{self, KtxFormat, KtxWrite};
use envmap_core::output::{check_new_file, commit_all, stage};
use envmap_core::scene_file::SceneFile;
use envmap_core::trace::Surroundings;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

/// `envmap bake-probes`'s flags.
#[derive(Args, Debug, Clone)]
pub struct BakeProbesArgs {
    /// The scene file whose [[probes]] to bake.
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// Folder to write probe-1.ktx2, probe-2.ktx2, ... and scene.toml into (made if
    /// missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Face size of each probe's cube map.
    #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(4..=1024))]
    pub size: u32,
    /// Samples a texel side (k × k rays traced, or texels drawn, a texel).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub rays: u32,
    /// What captures the probes: the GPU (as dynamic reflections do), or the CPU's ray
    /// tracer (reflections among the objects followed; minutes).
    #[arg(long, value_enum, default_value = "gpu")]
    pub backend: Backend,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Bake the probes of `args.scene` into `args.out`.
pub fn bake_probes(args: &BakeProbesArgs) -> Result<()> {
    let file = envmap_core::scene_file::load(&args.scene)?;
    let scene = &file.scene;
    if scene.probes.is_empty() {
        bail!("{}: the scene has no [[probes]] to bake", args.scene.display());
    }
    let dir = &args.out;
    if dir.exists() && !dir.is_dir() {
        bail!("{}: exists and is not a folder", dir.display());
    }
    let names: Vec<String> = (1..=scene.probes.len()).map(|i| format!("probe-{i}.ktx2")).collect();
    let scene_out = dir.join("scene.toml");
    for f in names.iter().map(|n| dir.join(n)).chain([scene_out.clone()]) {
        match check_new_file(&f, args.force) {
            Err(envmap_core::output::OutputError::NoFolder { .. }) | Ok(()) => {}
            Err(e) => return Err(e.into()),
        }
    }
    // The scene file first: a mistake in its paths is found before minutes of tracing.
    let text = rewritten(&args.scene, &file, dir, &names)?;
    let (spec, env, model) = environment_and_model(&file, &args.load)?;
    let world = Surroundings::of_environment(&spec).unwrap_or(Surroundings::distant(&env, scene));
    let start = Instant::now();
    let mut gpu = match args.backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(crate::progress::with_spinner("starting the GPU capture", || -> Result<_> {
            let mut gpu = envmap_render::Headless::new(1)?;
            eprintln!("GPU: {}", gpu.gpu.describe());
            crate::upload_env(&mut gpu, env.clone(), &scene.still())?;
            gpu.set_model(model.as_ref())?;
            Ok(gpu)
        })?),
    };
    let mut files = Vec::new();
    for (i, probe) in scene.probes.iter().enumerate() {
        let at = probe.position;
        let n = scene.probes.len();
        let cube = match gpu.as_mut() {
            Some(gpu) => {
                let what = format!("capturing probe {} of {n} at {at} on the GPU", i + 1);
                crate::progress::with_spinner(&what, || gpu.capture_probe(scene, at, (args.size, args.rays)))
                    .map_err(anyhow::Error::from)
            }
            None => {
                let rays = AtomicUsize::new(0);
                let total = 6 * (args.size as u64).pow(2) * (args.rays as u64).pow(2);
                let what = format!("tracing probe {} of {n} at {at}", i + 1);
                crate::progress::with_progress(&what, Some(total), &rays, || {
                    envmap_core::trace::capture::capture_probe(
                        scene,
                        (world, model.as_ref()),
                        at,
                        (args.size, args.rays),
                        Some(&rays),
                    )
                })
                .map_err(anyhow::Error::from)
            }
        }
        .with_context(|| format!("{}: probe {}", args.scene.display(), i + 1))?;
        let baked = crate::progress::with_spinner(&format!("prefiltering probe {}", i + 1), || {
            envmap_core::bake::bake(cube)
        });
        let opts = KtxWrite { format: KtxFormat::Rgba16f, zstd: false, metadata: baked.specular_metadata() };
        let path = dir.join(&names[i]);
        let bytes = ktx::encode_cube(&baked.specular, &opts).with_context(|| path.display().to_string())?;
        files.push((path, bytes));
    }
    files.push((scene_out.clone(), text.into_bytes()));
    let took = start.elapsed().as_secs_f64();
    crate::convert::in_new_folder(dir, |folder| {
        // All staged, then moved into place: a failure leaves none of them.
        let mut staged = Vec::new();
        for (path, bytes) in &files {
            staged.push(stage(&crate::convert::in_folder(folder, path), args.force, |w| {
                std::io::Write::write_all(w, bytes).map_err(|e| envmap_core::output::write_error(&e))
            })?);
        }
        commit_all(staged)?;
        Ok(())
    })?;
    eprintln!(
        "baked {} probes ({}² faces, {}x{} {} a texel) in {took:.1} s into {}; open {}",
        scene.probes.len(),
        args.size,
        args.rays,
        args.rays,
        if gpu.is_some() { "texels drawn on the GPU" } else { "rays traced" },
        dir.display(),
        scene_out.display()
    );
    Ok(())
}

/// What a scene file's probes are traced in: its environment spec (the built-in sky where
/// it names none), that environment, and its glTF model, if any.
pub fn environment_and_model(
    file: &SceneFile,
    load: &LoadArgs,
) -> Result<(String, envmap_core::CubeMap, Option<envmap_core::model::Model>)> {
    let spec = file.environment.clone().unwrap_or_else(|| "builtin:sky".into());
    let env = crate::load_spec(&spec, &load.load_options())?;
    let model = match &file.model {
        Some(path) => crate::progress::with_spinner(&format!("loading {}", path.display()), || {
            file.load_model(&load.model_limits())
        })
        .transpose()
        .with_context(|| path.display().to_string())?,
        None => None,
    };
    Ok((spec, env, model))
}

/// The cube maps of `scene`'s probes, in its order, loaded as environments are; an error
/// names the probe and the file, or says how to make a missing one.
pub fn load_cubes(scene: &envmap_core::Scene, load: &LoadArgs) -> Result<Vec<envmap_core::CubeMap>> {
    let mut cubes = Vec::with_capacity(scene.probes.len());
    for (i, p) in scene.probes.iter().enumerate() {
        let Some(path) = &p.cube else {
            bail!("probe {} has no cube map: bake the scene's probes with envmap bake-probes", i + 1);
        };
        let spec = path.display().to_string();
        cubes
            .push(crate::load_spec(&spec, &load.load_options()).with_context(|| format!("probe {}", i + 1))?);
    }
    Ok(cubes)
}

/// The scene file at `path` as an editable document, its paths (environment, models)
/// re-based onto `dir`, where the new file goes; comments kept. Also `dir`, absolute.
pub fn rebased(path: &Path, dir: &Path) -> Result<(toml_edit::DocumentMut, PathBuf)> {
    let fail = |m: String| anyhow::anyhow!("{}: {m}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| fail(format!("{e}")))?;
    let here = absolute(path.parent().unwrap_or(Path::new(".")))?;
    let there = absolute(dir)?;
    let rebase = |v: &str| -> String {
        if v.starts_with("builtin:") || Path::new(v).is_absolute() {
            return v.to_string();
        }
        relative(&there, &normal(&here.join(v))).display().to_string()
    };
    if let Some(e) = doc.get("environment").and_then(|v| v.as_str()).map(rebase) {
        doc["environment"] = toml_edit::value(e);
    }
    if let Some(objects) = doc.get_mut("objects").and_then(|o| o.as_array_of_tables_mut()) {
        for o in objects.iter_mut() {
            if let Some(m) = o.get("model").and_then(|v| v.as_str()).map(rebase) {
                o["model"] = toml_edit::value(m);
            }
        }
    }
    Ok((doc, there))
}

/// The scene file's text with each probe's `cube` naming its bake, re-based onto `dir`.
fn rewritten(path: &Path, file: &SceneFile, dir: &Path, names: &[String]) -> Result<String> {
    let fail = |m: String| anyhow::anyhow!("{}: {m}", path.display());
    let (mut doc, there) = rebased(path, dir)?;
    let probes = doc
        .get_mut("probes")
        .and_then(|p| p.as_array_of_tables_mut())
        .ok_or_else(|| fail("its probes are not written as [[probes]] tables".into()))?;
    for (t, name) in probes.iter_mut().zip(names) {
        t["cube"] = toml_edit::value(name.as_str());
    }
    let out = format!(
        "# Written by envmap bake-probes from {}: each probe's cube is its bake.\n{doc}",
        path.display()
    );
    // Read back as the viewer will read it: the same scene, the cubes named.
    let again = envmap_core::scene_file::parse(&out, &there).map_err(fail)?;
    let want: Vec<Option<PathBuf>> = names.iter().map(|n| Some(there.join(n))).collect();
    let got: Vec<Option<PathBuf>> = again.scene.probes.iter().map(|p| p.cube.clone()).collect();
    if got != want || again.scene.props.len() != file.scene.props.len() {
        bail!("{}: the rewritten scene file does not read back as the same scene", path.display());
    }
    Ok(out)
}

fn absolute(p: &Path) -> Result<PathBuf> {
    let p = if p.as_os_str().is_empty() { Path::new(".") } else { p };
    Ok(normal(&std::path::absolute(p).with_context(|| p.display().to_string())?))
}

/// `p` with `.` and `..` resolved by name.
fn normal(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// `to` as a path from `from` (both absolute and normal).
fn relative(from: &Path, to: &Path) -> PathBuf {
    let (a, b): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let shared = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in shared..a.len() {
        out.push("..");
    }
    for c in &b[shared..] {
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_made_relative_to_the_new_folder() {
        assert_eq!(relative(Path::new("/a/b/out"), Path::new("/a/b/m.glb")), PathBuf::from("../m.glb"));
        assert_eq!(relative(Path::new("/a"), Path::new("/a/x/y.glb")), PathBuf::from("x/y.glb"));
        assert_eq!(normal(Path::new("/a/./b/../c")), PathBuf::from("/a/c"));
    }
}
