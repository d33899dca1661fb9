//! The canvas: the camera that follows the view ([`crate::view`]), the page and grid behind the
//! shapes, and the motion paths over them (the tools draw their own overlays: selection
//! handles, bones and joints).

pub mod camera;
pub mod motion_path;

pub mod page;

pub use camera::CanvasView;

/// Another document's page comes into view when it replaces the open one.
pub fn fit_replaced_document(
    replaced: bevy::prelude::On<crate::document_session::DocumentReplaced>,
    view: Option<bevy::prelude::ResMut<CanvasView>>,
) {
    if let Some(mut view) = view {
        view.fit(replaced.page_size);
    }
}
