//! `envmap probes suggest`: reflection probes placed by measured error
//! ([`envmap_core::trace::placement`]), written as a scene file (the input's, its
//! `[[probes]]` replaced), with the error for 1..N probes.

use crate::args::LoadArgs;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use envmap_core::Parallax;
use envmap_core::output::{check_new_file, write_atomic};
use envmap_core::trace::Surroundings;
use envmap_core::trace::placement::{self, SuggestSettings};
use std::path::PathBuf;
use std::sync::atomic::AtomicUsize;

/// `envmap probes ...`.
#[derive(Subcommand, Debug, Clone)]
pub enum ProbesCommand {
    /// Place N probes where they lower the error of the scene's reflections against the
    /// ray-traced truth most (greedily, over candidates fitted to the geometry), and write
    /// the scene with them, and the error for 1..N probes.
    Suggest(SuggestArgs),
}

/// `envmap probes suggest`'s flags.
#[derive(Args, Debug, Clone)]
pub struct SuggestArgs {
    /// The scene file (its camera gives the view whose reflections are measured).
    #[arg(value_name = "SCENE")]
    pub scene: PathBuf,
    /// How many probes to place.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub count: u8,
    /// The scene file to write: the input with its [[probes]] replaced (bake them next).
    #[arg(long, value_name = "FILE.toml")]
    pub out: PathBuf,
    /// Candidate capture points a side of the grid over the scene's bounds.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub grid: u32,
    /// How the probes' lookups correct for parallax (written into the scene, and how
    /// candidates are judged): depth, by the distances each bake keeps; box, projected
    /// onto the proxy box.
    #[arg(long, default_value = "depth", value_parser = parallax_parser())]
    pub parallax: Parallax,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// `--parallax`'s values: the scene file's names ([`Parallax::name`]).
fn parallax_parser() -> impl clap::builder::TypedValueParser<Value = Parallax> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Parallax::ALL.map(Parallax::name))
        .map(|name: String| Parallax::from_name(&name).expect("one of the names offered"))
}

/// Run `envmap probes ...`.
pub fn run(cmd: &ProbesCommand) -> Result<()> {
    let ProbesCommand::Suggest(args) = cmd;
    check_new_file(&args.out, args.force)?;
    let file = envmap_core::scene_file::load(&args.scene)?;
    let (spec, env, model) = crate::probes::environment_and_model(&file, &args.load)?;
    let scene = &file.scene;
    let camera = file.camera.unwrap_or_default();
    let world = Surroundings::of_environment(&spec).unwrap_or(Surroundings::distant(&env, scene));
    let settings = SuggestSettings {
        count: args.count as usize,
        grid: args.grid,
        parallax: args.parallax,
        ..SuggestSettings::default()
    };
    let total = placement::candidate_count(args.grid) * (1 + settings.count);
    let done = AtomicUsize::new(0);
    let found = crate::progress::with_progress("placing probes", Some(total as u64), &done, || {
        placement::suggest(scene, (world, model.as_ref()), &env, &camera, &settings, Some(&done))
    })
    .with_context(|| args.scene.display().to_string())?;
    println!("| probes | mean error (8-bit sRGB codes) over {} reflection samples |", found.samples);
    println!("|---|---|");
    for (i, e) in found.errors.iter().enumerate() {
        println!(
            "| {} | {e:.2} |",
            if i == 0 { "none (the environment)".to_string() } else { i.to_string() }
        );
    }
    let dir = args.out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let (mut doc, there) = crate::probes::rebased(&args.scene, dir)?;
    doc.remove("probes");
    let mut tables = toml_edit::ArrayOfTables::new();
    for p in &found.probes {
        let mut t = toml_edit::Table::new();
        let array = |v: glam::Vec3| v.to_array().into_iter().map(rounded).collect::<toml_edit::Array>();
        let v = |v: glam::Vec3| toml_edit::value(array(v));
        let pair =
            |b: [glam::Vec3; 2]| toml_edit::value(b.map(array).into_iter().collect::<toml_edit::Array>());
        t["position"] = v(p.position);
        t["proxy"] = pair(p.proxy);
        t["influence"] = pair(p.influence);
        t["blend"] = v(p.blend);
        t["parallax"] = toml_edit::value(p.parallax.name());
        tables.push(t);
    }
    doc.insert("probes", toml_edit::Item::ArrayOfTables(tables));
    let errors: Vec<String> = found.errors.iter().map(|e| format!("{e:.2}")).collect();
    let text = format!(
        "# Written by envmap probes suggest --count {} from {}: the mean error of the view's\n\
         # reflections with 0..{} probes: {} (8-bit codes). Bake them: envmap bake-probes.\n{doc}",
        args.count,
        args.scene.display(),
        found.probes.len(),
        errors.join(", ")
    );
    let again = envmap_core::scene_file::parse(&text, &there).map_err(|e| anyhow::anyhow!("{e}"))?;
    if again.scene.probes.len() != found.probes.len() {
        bail!("{}: the written scene does not read back with its probes", args.out.display());
    }
    write_atomic(&args.out, args.force, |w| {
        std::io::Write::write_all(w, text.as_bytes()).map_err(|e| envmap_core::output::write_error(&e))
    })?;
    eprintln!(
        "placed {} probes from {} candidates; wrote {} (bake it: envmap bake-probes {} --out DIR)",
        found.probes.len(),
        found.candidates,
        args.out.display(),
        args.out.display()
    );
    Ok(())
}

/// `x` to a thousandth, as a TOML float that reads as written.
fn rounded(x: f32) -> f64 {
    (x as f64 * 1000.0).round() / 1000.0
}
