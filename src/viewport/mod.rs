//! The canvas: the view transform (pan and zoom), the camera that follows it, the page and grid
//! behind the shapes, and the overlays drawn over them (selection handles, bones and joints,
//! motion paths).

pub mod bones;
pub mod camera;
pub mod motion_path;
pub mod overlay;
pub mod page;

pub use camera::CanvasView;
