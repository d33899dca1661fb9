//! Editor integration tests: the editor runs headless (no window system, no GPU for most tests)
//! and is driven through the same mouse and keyboard messages a window produces.

mod harness;

mod drawing;
mod panels;
mod render;
mod robustness;
mod transform;
mod viewport;
