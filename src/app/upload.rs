//! Uploading a big plant to the GPU off the UI thread: building the leaf instances and writing a
//! mature tree's buffers (hundreds of MB) takes longer than a frame, so the viewport hands it to a
//! thread and keeps drawing the plant it has until the new one is there.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError, channel};

use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::Preset;
use crate::render::{PlantDrawData, PlantRenderer};

/// Plants with fewer triangles and leaves than this (all levels together) are uploaded on the UI
/// thread at once: a few milliseconds, and tests see the plant in the same frame.
pub(crate) const BACKGROUND_UPLOAD_MIN_ITEMS: usize = 300_000;

/// Whether `mesh` is big enough to upload in the background, or has an impostor (decoding its
/// two atlas PNGs takes tens of milliseconds at 1024 px).
pub(crate) fn uploads_in_background(mesh: &PlantMesh) -> bool {
    let triangles: usize = mesh.triangles_per_lod().iter().sum();
    mesh.impostor.is_some() || triangles + mesh.leaves.len() >= BACKGROUND_UPLOAD_MIN_ITEMS
}

/// An upload running on its own thread.
pub(crate) struct Upload {
    /// The state's `shown_version` being uploaded.
    pub version: u64,
    /// Whether it is a growing preview.
    pub preview: bool,
    rx: Receiver<PlantDrawData>,
}

/// What polling an upload found.
pub(crate) enum UploadPoll {
    /// Still running.
    Running,
    /// Done: the plant's buffers.
    Done(Box<PlantDrawData>),
    /// The thread ended without a result (it panicked).
    Failed,
}

impl Upload {
    /// Starts uploading `mesh` on a thread of its own (its impostor's atlas included, through
    /// `renderer`); `notify` wakes the UI when it is done.
    pub(crate) fn start(
        device: &wgpu::Device,
        renderer: Arc<PlantRenderer>,
        mesh: Arc<PlantMesh>,
        preset: Preset,
        version: u64,
        preview: bool,
        notify: Arc<dyn Fn() + Send + Sync>,
    ) -> Result<Self, String> {
        let (tx, rx) = channel();
        let device = device.clone();
        std::thread::Builder::new()
            .name("sylva-upload".into())
            .spawn(move || {
                let draw = PlantDrawData::new(&device, &mesh, &preset);
                renderer.upload_impostor(&draw);
                // The viewport may have moved on (closed); nothing to do then.
                let _ = tx.send(draw);
                notify();
            })
            .map_err(|e| format!("could not start an upload thread: {e}"))?;
        Ok(Self { version, preview, rx })
    }

    /// Whether it is done.
    pub(crate) fn poll(&self) -> UploadPoll {
        match self.rx.try_recv() {
            Ok(d) => UploadPoll::Done(Box::new(d)),
            Err(TryRecvError::Empty) => UploadPoll::Running,
            Err(TryRecvError::Disconnected) => UploadPoll::Failed,
        }
    }
}
