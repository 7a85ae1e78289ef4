//! Soak: the viewer, headless, switches environments 200 times and models 50 times
//! (built-in and loaded from files); after a warm-up, resident memory and live GPU
//! textures stay flat (at most 10 % growth). Its own test binary, so that no other test
//! shares the process whose memory it measures.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;

use egui_kittest::Harness;
use envmap_testkit::data as testdata;
use envmap_viewer::{ObjectChoice, ViewerApp, ViewerOptions};

/// Resident memory of this process, in bytes (Linux).
fn resident() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

fn settle(h: &mut Harness<'static, ViewerApp>) {
    let pace = (1000, std::time::Duration::from_millis(5));
    support::wait_until(h, pace, "a load", |a| !a.is_loading() && !a.is_preparing());
    // Draw a frame as a window would: its submission is what hands uploads to the GPU
    // and lets wgpu free what finished work leaves (kittest draws only when asked).
    h.render().unwrap();
}

#[test]
fn switching_200_environments_and_50_models_keeps_memory_and_textures_flat() {
    let (Some(envs), Some(gltf)) = (testdata::data("cubemaps"), testdata::data("gltf")) else { return };
    let Some(before) = resident() else {
        envmap_testkit::skip("no /proc/self/statm: resident memory cannot be read here");
        return;
    };
    let options = ViewerOptions { face_size: Some(128), ..Default::default() };
    let Some((mut h, device)) = support::viewer_on_own_device(options, egui::vec2(800.0, 500.0)) else {
        return;
    };
    h.run_steps(3);
    let specs = [
        "builtin:sky".to_string(),
        envs.join("Creek").display().to_string(),
        "builtin:debug".to_string(),
        envs.join("SaintLazarusChurch").display().to_string(),
    ];
    let models = [gltf.join("Fox/Fox.glb"), gltf.join("BoxTextured/BoxTextured.glb")];
    let ctx = h.ctx.clone();
    // Live GPU textures: wgpu's count of texture views and bytes of texture memory (its
    // count of textures itself reads negative on lavapipe, so it is not used).
    let textures = |d: &wgpu::Device| {
        let c = d.get_internal_counters().hal;
        (c.texture_views.read(), c.texture_memory.read(), c.buffer_memory.read())
    };
    let mut marks = Vec::new();
    // Four environment switches to each model switch: 200 and 50, warm-up included.
    for i in 0..200 {
        h.state_mut().load(&ctx, specs[i % specs.len()].clone(), 0.0);
        settle(&mut h);
        assert!(h.state().last_error().is_none(), "{:?}", h.state().last_error());
        if i % 4 == 3 {
            let m = i / 4;
            match m % 4 {
                0 | 2 => h.state_mut().load_model(&ctx, models[m / 2 % 2].display().to_string(), 0.0),
                1 => h.state_mut().settings_mut().object = ObjectChoice::Sphere,
                _ => h.state_mut().settings_mut().object = ObjectChoice::Cube,
            }
            settle(&mut h);
        }
        if i == 39 || i == 199 {
            marks.push((resident().unwrap(), textures(&device)));
        }
    }
    // Both marks fall at the same point of the cycles (environment 4 of 4, model 2 of 4).
    let [(rss0, (views0, tmem0, bmem0)), (rss1, (views1, tmem1, bmem1))] = marks[..] else { unreachable!() };
    let mib = |b: f64| b / (1 << 20) as f64;
    let line = format!(
        "soak: resident {:.0} MiB at start, {:.0} MiB after warm-up (40 environments, 10 models), {:.0} MiB after \
         200 and 50 ({:+.1} %); GPU texture views {views0} then {views1}, texture memory {:.1} then {:.1} MiB, \
         buffer memory {:.1} then {:.1} MiB",
        mib(before as f64),
        mib(rss0 as f64),
        mib(rss1 as f64),
        (rss1 as f64 / rss0 as f64 - 1.0) * 100.0,
        mib(tmem0 as f64),
        mib(tmem1 as f64),
        mib(bmem0 as f64),
        mib(bmem1 as f64),
    );
    eprintln!("{line}");
    let _ = std::fs::write(envmap_testkit::repo_root().join("target/soak.txt"), format!("{line}\n"));
    assert!(views0 > 0 && tmem0 > 0, "wgpu's counters read nothing: {line}");
    let flat = |a: isize, b: isize| b as f64 <= a as f64 * 1.10;
    assert!(rss1 as f64 <= rss0 as f64 * 1.10, "{line}");
    assert!(flat(views0, views1) && flat(tmem0, tmem1) && flat(bmem0, bmem1), "{line}");
}
