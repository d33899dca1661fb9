//! Editor integration tests: the editor runs headless (no window system, no GPU for most tests)
//! and is driven through the same mouse and keyboard messages a window produces.

mod harness;

mod arrange;
mod bake;
mod batched;
mod chains;
mod clips;
mod documents;
mod drawing;
mod equals_game;
mod escape;
mod export;
mod graph;
mod history;
mod hostile;
mod images;
mod keys;
mod layers;
mod motion;
mod onion;
mod opacity;
mod panels;
mod pivot;
mod render;
mod rig;

mod robustness;
mod swatches;
mod timeline;
mod transform;
mod viewport;
