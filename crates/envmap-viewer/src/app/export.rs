//! Save PNG in the browser: the view (or a chosen size) rendered offscreen, read back
//! without blocking, encoded, and handed to the browser as a download. The desktop
//! writes files instead (`windows`: F12 and Render…).

use super::ViewerApp;
use crate::gpu_view::ViewerGpu;
use std::sync::Mutex;

/// The outcome of the last export, which the app shows when it arrives.
#[derive(Default)]
pub(crate) struct Export {
    // One at a time: the offscreen target's readback buffer is shared.
    busy: std::sync::atomic::AtomicBool,
    outcome: Mutex<Option<Result<String, String>>>,
}

impl ViewerApp {
    /// Render the scene at `size` and download it as `envmap-WxH.png`.
    pub(super) fn save_png(&mut self, frame: &eframe::Frame, scene: &envmap_core::Scene, size: (u32, u32)) {
        use std::sync::atomic::Ordering;
        let Some(rs) = frame.wgpu_render_state() else { return };
        if self.export.busy.swap(true, Ordering::AcqRel) {
            self.last_error = Some("the last PNG is still being saved".into());
            return;
        }
        let unread = {
            let mut renderer = rs.renderer.write();
            match renderer.callback_resources.get_mut::<ViewerGpu>() {
                Some(gpu) => gpu
                    .render_unread(&rs.device, &rs.queue, scene, &self.settings.camera, size)
                    .map_err(|e| e.to_string()),
                None => Err("no renderer".into()),
            }
        };
        let (unread, gl) = match unread {
            Ok(u) => u,
            Err(e) => {
                self.export.busy.store(false, Ordering::Release);
                self.last_error = Some(format!("cannot save the PNG: {e}"));
                return;
            }
        };
        self.status = Some(format!("saving a {}x{} PNG…", size.0, size.1));
        let (export, device, ctx) = (self.export.clone(), rs.device.clone(), self.ctx.clone());
        let name = format!("envmap-{}x{}.png", size.0, size.1);
        wasm_bindgen_futures::spawn_local(async move {
            let result = async {
                crate::gpu_view::map_for_reading(&unread.buffer, unread.bytes(), &device, gl).await?;
                let image = {
                    let data =
                        unread.buffer.slice(..unread.bytes()).get_mapped_range().map_err(|e| e.to_string());
                    let image = data.and_then(|d| unread.image(&d).map_err(|e| e.to_string()));
                    unread.buffer.unmap();
                    image?
                };
                let mut png = Vec::new();
                image
                    .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                    .map_err(|e| e.to_string())?;
                download(&name, &png)?;
                Ok::<_, String>(format!("saved {name} (a download)"))
            }
            .await;
            if let Ok(mut o) = export.outcome.lock() {
                *o = Some(result);
            }
            export.busy.store(false, Ordering::Release);
            ctx.request_repaint();
        });
    }

    /// Show how the last export went, once it has.
    pub(super) fn poll_export(&mut self) {
        let outcome = self.export.outcome.lock().ok().and_then(|mut o| o.take());
        match outcome {
            Some(Ok(said)) => self.status = Some(said),
            Some(Err(e)) => self.last_error = Some(format!("cannot save the PNG: {e}")),
            None => {}
        }
    }
}

/// Hand `bytes` to the browser as a download named `name`.
fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    use wasm_bindgen::JsCast;
    let js = |e: wasm_bindgen::JsValue| e.as_string().unwrap_or_else(|| format!("{e:?}"));
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("image/png");
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let doc = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
    let a: web_sys::HtmlAnchorElement =
        doc.create_element("a").map_err(js)?.dyn_into().map_err(|_| "no anchor element")?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    // The download has taken the blob by the next task; free it then.
    let free = wasm_bindgen::closure::Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(free.unchecked_ref(), 1000);
    }
    Ok(())
}
