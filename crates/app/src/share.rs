//! Save, open, links and export: the setup as the scenario TOML (a file dialog natively, a
//! download and an upload in the browser), the link that reproduces the run (`#v1=…`,
//! [`brazo_sim::link`]), the recorded traces as `brazo run`'s CSV, any view or the whole window
//! as PNG, and the comparison table as CSV.
//!
//! Dialogs never block the UI: natively each runs on its own thread (rfd), in the browser in a
//! future; results arrive through a channel polled once a frame. The dialogs sit behind
//! [`Dialogs`] so that tests drive save and open with a fixed path.

use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;

/// What a dialog gave back.
#[derive(Debug)]
pub enum Outcome {
    /// A file was read: its name and text.
    Opened { name: String, text: String },
    /// Files read together (dropped on the window, or picked at once in the browser): each
    /// one's name and bytes; a URDF among them takes the meshes among them.
    Files(Vec<NamedBytes>),
    /// Bytes were stored under this name or path.
    Saved(String),
    /// The user closed the dialog.
    Cancelled,
    /// Reading or writing failed.
    Failed(String),
}

/// A file's name and bytes.
pub type NamedBytes = (String, Arc<[u8]>);

/// File dialogs (native: rfd on a thread; browser: an upload input and a download link).
pub trait Dialogs {
    /// Asks for a TOML file and sends its text (or why not) to `tx`.
    fn open(&self, tx: Sender<Outcome>);
    /// Stores `bytes` under a name the user chooses, `suggested` first.
    fn save(&self, suggested: &str, bytes: Vec<u8>, tx: Sender<Outcome>);
}

/// The platform's dialogs.
#[derive(Default)]
pub struct SystemDialogs;

/// What an empty answer from the native dialog means: a dialog that answered within this time
/// never showed (rfd found neither xdg-desktop-portal nor zenity); slower, the user cancelled.
#[cfg(not(target_arch = "wasm32"))]
const NO_DIALOG_WITHIN: std::time::Duration = std::time::Duration::from_millis(300);

/// The outcome of a native dialog that gave no file after `elapsed`.
#[cfg(not(target_arch = "wasm32"))]
pub fn no_file(elapsed: std::time::Duration) -> Outcome {
    if elapsed < NO_DIALOG_WITHIN {
        Outcome::Failed(
            "no file dialog could be shown (it needs xdg-desktop-portal or zenity): open a file \
             with brazo-app --scenario FILE, keep a setup with Copy link or --save-scenario"
                .into(),
        )
    } else {
        Outcome::Cancelled
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Dialogs for SystemDialogs {
    fn open(&self, tx: Sender<Outcome>) {
        std::thread::spawn(move || {
            let asked = std::time::Instant::now();
            let picked = rfd::FileDialog::new()
                .set_title("Open a Brazo scenario or an arm (URDF)")
                .add_filter("Brazo scenario (TOML) or arm (URDF)", &["toml", "urdf"])
                .add_filter("all files", &["*"])
                .pick_file();
            let outcome = match picked {
                None => no_file(asked.elapsed()),
                Some(path) => match std::fs::read_to_string(&path) {
                    Ok(text) => Outcome::Opened {
                        name: path.display().to_string(),
                        text,
                    },
                    Err(e) => Outcome::Failed(format!("{}: {e}", path.display())),
                },
            };
            // The app may have closed meanwhile: nothing to tell.
            tx.send(outcome).ok();
        });
    }

    fn save(&self, suggested: &str, bytes: Vec<u8>, tx: Sender<Outcome>) {
        let suggested = suggested.to_string();
        std::thread::spawn(move || {
            let asked = std::time::Instant::now();
            let ext = suggested.rsplit('.').next().unwrap_or("").to_string();
            let picked = rfd::FileDialog::new()
                .set_title("Save")
                .set_file_name(&suggested)
                .add_filter(ext.to_uppercase(), &[ext.as_str()])
                .save_file();
            let outcome = match picked {
                None => no_file(asked.elapsed()),
                Some(path) => write_file(&path, &bytes),
            };
            tx.send(outcome).ok();
        });
    }
}

/// Writes `bytes` to `path`.
#[cfg(not(target_arch = "wasm32"))]
pub fn write_file(path: &std::path::Path, bytes: &[u8]) -> Outcome {
    match std::fs::write(path, bytes) {
        Ok(()) => Outcome::Saved(path.display().to_string()),
        Err(e) => Outcome::Failed(format!("{}: {e}", path.display())),
    }
}

#[cfg(target_arch = "wasm32")]
impl Dialogs for SystemDialogs {
    fn open(&self, tx: Sender<Outcome>) {
        // Several files at once: an arm's URDF with its STL meshes.
        let dialog = rfd::AsyncFileDialog::new()
            .set_title("Open a Brazo scenario, or an arm (URDF, with its STL meshes)")
            .add_filter(
                "Brazo scenario (TOML) or arm (URDF, STL)",
                &["toml", "urdf", "stl"],
            );
        wasm_bindgen_futures::spawn_local(async move {
            let outcome = match dialog.pick_files().await {
                None => Outcome::Cancelled,
                Some(files) => {
                    let mut read = Vec::with_capacity(files.len());
                    for file in files {
                        let bytes: Arc<[u8]> = file.read().await.into();
                        read.push((file.file_name(), bytes));
                    }
                    Outcome::Files(read)
                }
            };
            tx.send(outcome).ok();
        });
    }

    fn save(&self, suggested: &str, bytes: Vec<u8>, tx: Sender<Outcome>) {
        let outcome = match crate::browser::download(suggested, &bytes) {
            Ok(()) => Outcome::Saved(format!("{suggested} (downloaded)")),
            Err(e) => Outcome::Failed(e),
        };
        tx.send(outcome).ok();
    }
}

/// Which part of the window a PNG shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PngPart {
    Window,
    /// One of the views, in [`crate::views::Views`]' order.
    View(usize),
}

/// A PNG export waiting for its screenshot.
struct PendingPng {
    part: PngPart,
    /// Points; cropped after the screenshot.
    rect: egui::Rect,
    name: String,
    image: Arc<std::sync::Mutex<Option<Arc<egui::ColorImage>>>>,
    requested: bool,
}

/// The File section's state.
pub struct ShareUi {
    pub dialogs: Box<dyn Dialogs>,
    tx: Sender<Outcome>,
    rx: Receiver<Outcome>,
    png: Option<PendingPng>,
    /// The last result, shown under the buttons: (text, is an error).
    pub message: Option<(String, bool)>,
    /// Whether a dialog is open (its buttons wait).
    pub busy: bool,
}

impl Default for ShareUi {
    fn default() -> Self {
        let (tx, rx) = channel();
        Self {
            dialogs: Box::new(SystemDialogs),
            tx,
            rx,
            png: None,
            message: None,
            busy: false,
        }
    }
}

impl ShareUi {
    /// Opens the dialog for a scenario file.
    pub fn open(&mut self) {
        self.busy = true;
        self.dialogs.open(self.tx.clone());
    }

    /// Stores `bytes` through the save dialog (a download in the browser).
    pub fn save(&mut self, suggested: &str, bytes: Vec<u8>) {
        self.busy = true;
        self.dialogs.save(suggested, bytes, self.tx.clone());
    }

    /// A file read elsewhere (a dropped file, in the browser read asynchronously) arrives
    /// as a dialog's does.
    pub fn sender(&self) -> Sender<Outcome> {
        self.tx.clone()
    }

    /// The files opened since the last call, each set of files opened together as one (the
    /// rest is reported in `message`).
    pub fn poll(&mut self) -> Vec<Vec<NamedBytes>> {
        let mut opened = Vec::new();
        while let Ok(outcome) = self.rx.try_recv() {
            self.busy = false;
            match outcome {
                Outcome::Opened { name, text } => {
                    opened.push(vec![(name, text.into_bytes().into())])
                }
                Outcome::Files(files) => opened.push(files),
                Outcome::Saved(to) => self.message = Some((format!("saved {to}"), false)),
                Outcome::Cancelled => {}
                Outcome::Failed(e) => self.message = Some((e, true)),
            }
        }
        opened
    }

    /// Asks for a PNG of `part` (drawn at `rect`), written once the next frame's screenshot
    /// arrives.
    pub fn request_png(&mut self, part: PngPart, rect: egui::Rect, name: String) {
        self.png = Some(PendingPng {
            part,
            rect,
            name,
            image: Arc::default(),
            requested: false,
        });
    }

    /// Drives a pending PNG export: requests the screenshot, then crops, encodes and saves it.
    pub fn png_step(&mut self, ctx: &egui::Context) {
        let Some(p) = &mut self.png else { return };
        if !p.requested {
            p.requested = true;
            let slot = p.image.clone();
            ctx.request_screenshot(move |img| {
                *slot
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(img);
            });
            ctx.request_repaint();
            return;
        }
        let image = p
            .image
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        let Some(image) = image else {
            ctx.request_repaint();
            return;
        };
        let img = match p.part {
            PngPart::Window => (*image).clone(),
            PngPart::View(_) => crop(&image, p.rect, ctx.pixels_per_point()),
        };
        let name = p.name.clone();
        self.png = None;
        match encode_png(&img) {
            Ok(bytes) => self.save(&name, bytes),
            Err(e) => self.message = Some((format!("PNG: {e}"), true)),
        }
    }

    /// Whether a PNG export is under way.
    pub fn png_pending(&self) -> bool {
        self.png.is_some()
    }
}

/// The part of `img` under `rect` (points), clamped to the image.
pub fn crop(img: &egui::ColorImage, rect: egui::Rect, pixels_per_point: f32) -> egui::ColorImage {
    let [w, h] = img.size;
    let px = |v: f32, max: usize| ((v * pixels_per_point).round().max(0.0) as usize).min(max);
    let (x0, x1) = (px(rect.min.x, w), px(rect.max.x, w));
    let (y0, y1) = (px(rect.min.y, h), px(rect.max.y, h));
    let (cw, ch) = (x1.saturating_sub(x0), y1.saturating_sub(y0));
    let mut pixels = Vec::with_capacity(cw * ch);
    for y in y0..y0 + ch {
        pixels.extend_from_slice(&img.pixels[y * w + x0..y * w + x0 + cw]);
    }
    egui::ColorImage::new([cw, ch], pixels)
}

/// An RGBA PNG of `img`.
///
/// # Errors
/// An empty image, or the encoder's error.
pub fn encode_png(img: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = img.size;
    if w == 0 || h == 0 {
        return Err("the view is not on screen".into());
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        let bytes: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
        writer.write_image_data(&bytes).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A file name from a scenario's name: lower case, words joined by `_`, at most 48 characters.
pub fn file_stem(name: &str) -> String {
    let mut stem = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            stem.push(c.to_ascii_lowercase());
        } else if !stem.ends_with('_') && !stem.is_empty() {
            stem.push('_');
        }
        if stem.len() >= 48 {
            break;
        }
    }
    let stem = stem.trim_end_matches('_');
    if stem.is_empty() {
        "brazo".into()
    } else {
        stem.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_are_plain() {
        assert_eq!(
            file_stem("Feeding motion: spoon-tip circle, sliding mode with tanh"),
            "feeding_motion_spoon_tip_circle_sliding_mode_wit"
        );
        assert_eq!(file_stem("  (19) α = 2.9"), "19_2_9");
        assert_eq!(file_stem(""), "brazo");
        assert_eq!(file_stem("ééé"), "brazo");
    }

    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn a_dialog_that_never_showed_says_so() {
        use std::time::Duration;
        assert!(
            matches!(no_file(Duration::from_millis(5)), Outcome::Failed(m) if m.contains("zenity"))
        );
        assert!(matches!(
            no_file(Duration::from_secs(4)),
            Outcome::Cancelled
        ));
    }

    #[test]
    fn crops_are_clamped() {
        let img = egui::ColorImage::filled([10, 8], egui::Color32::RED);
        let c = crop(
            &img,
            egui::Rect::from_min_max(egui::pos2(2.0, 1.0), egui::pos2(30.0, 3.0)),
            2.0,
        );
        assert_eq!(c.size, [6, 4]);
        let none = crop(
            &img,
            egui::Rect::from_min_max(egui::pos2(20.0, 20.0), egui::pos2(30.0, 30.0)),
            1.0,
        );
        assert_eq!(none.size, [0, 0]);
        assert!(encode_png(&none).is_err());
        assert!(encode_png(&c).is_ok_and(|b| b.starts_with(&[0x89, b'P', b'N', b'G'])));
    }
}
