//! The canvas: the view transform (pan and zoom), the camera that follows it, the page and grid
//! behind the shapes, and the overlays drawn over them.

pub mod camera;
pub mod overlay;
pub mod page;

pub use camera::CanvasView;
