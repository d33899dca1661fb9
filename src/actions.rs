//! Editor actions: what key bindings, menus and tool-box buttons ask for, as data, with the
//! tools they name and the File menu's state. One exclusive system, `dispatch::handle_actions`,
//! carries them out, so a menu item and its shortcut do exactly the same thing.

use std::path::PathBuf;

use bevy::prelude::*;

/// Zoom factor of one zoom-in or zoom-out step.
pub const ZOOM_STEP: f32 = 1.25;

/// Something the user asked the editor to do.
#[derive(Message, Clone, Debug, PartialEq)]
pub enum EditorAction {
    /// Make a tool active.
    SelectTool(Tool),
    /// Delete the selected shapes.
    DeleteSelection,
    /// Abandon the drag in progress, or else clear the selection (Escape).
    Cancel,
    /// Abandon the gestures in progress and keep the selection (Escape while a panel has the
    /// keyboard: a field being edited, a graph being dragged).
    CancelGestures,
    /// Undo the last command.
    Undo,
    /// Redo the last undone command.
    Redo,
    /// Select every shape.
    SelectAll,
    /// Move the selected shapes in the draw order.
    Order(crate::draw_order::OrderStep),
    /// Edit the clip list or show another clip.
    Clip(crate::clip_list::ClipEdit),
    /// Play the shown clip, then cross-fade into clip `to` over `seconds`, as a game would.
    PreviewMix {
        /// The clip mixed into.
        to: String,
        /// The mix's length.
        seconds: f32,
    },
    /// Duplicate the selected shapes with their children, keys and IK chains (Ctrl+D).
    Duplicate,
    /// Copy the selected shapes (or the selected keys) to the clipboard.
    Copy,
    /// Copy the selected shapes to the clipboard and delete them.
    Cut,
    /// Paste shapes from the clipboard (or copied keys at the playhead).
    Paste,
    /// Paste this document text's shapes (what the clipboard held).
    PasteText(String),
    /// Put the playhead on the first frame.
    FirstFrame,
    /// Put the playhead on the last frame.
    LastFrame,
    /// Zoom in about the canvas centre.
    ZoomIn,
    /// Zoom out about the canvas centre.
    ZoomOut,
    /// Fit the page in the canvas.
    FitPage,
    /// Quit the editor (asks first when there are unsaved changes).
    Quit,
    /// Start a new document (asks first when there are unsaved changes).
    New,
    /// Choose a document to open (asks first when there are unsaved changes).
    Open,
    /// Open this file (asks first when there are unsaved changes).
    OpenPath(PathBuf),
    /// Open this file, chosen in the Open dialog (the question was asked before the dialog).
    OpenChosen(PathBuf),
    /// Save to the document's file, or ask for one.
    Save,
    /// Save under a new name.
    SaveAs,
    /// Save to this file (the answer of the Save As dialog).
    SaveTo(PathBuf),
    /// Unsaved-changes prompt: save, then go on.
    ConfirmSave,
    /// Unsaved-changes prompt: discard the changes and go on.
    ConfirmDiscard,
    /// Unsaved-changes prompt: do nothing.
    ConfirmCancel,
    /// Take the document recovered after a crash.
    Recover,
    /// Throw the recovered document away.
    DiscardRecovery,
    /// Close the error message.
    DismissError,
    /// The file dialog was closed without choosing.
    CancelDialog,
    /// Play or pause (Space).
    PlayPause,
    /// Step the playhead by this many frames (arrow keys), pausing.
    StepFrames(i64),
    /// Jump to the previous key of the selected shapes (or of any shape).
    PrevKey,
    /// Jump to the next key.
    NextKey,
    /// Show or hide the selected shapes' motion paths (View > Motion paths).
    ToggleMotionPaths,
    /// Input a panel refused: the reason goes to the status line.
    Refused(String),
    /// Put the playhead on a frame (scrubbing).
    SeekFrame(u32),
    /// Loop playback on or off.
    ToggleLoop,
    /// Record a key for the selected shapes at the playhead (K).
    RecordKey,
    /// Delete the selected keys.
    DeleteKeys,
    /// Copy the selected keys.
    CopyKeys,
    /// Paste copied keys at the playhead.
    PasteKeys,
    /// Set how the selected keys leave for the next key.
    SetKeyTiming(inbetween_keyframes::Timing),
    /// Set every graph handle side of the selected keys to one kind.
    SetKeyHandles(inbetween_keyframes::HandleKind),
    /// Record keys whenever a shape is edited, on or off.
    ToggleAutoKey,
    /// Set the document's frame rate and length.
    SetTiming {
        /// Frames per second (1 to 240).
        fps: f32,
        /// Length in frames.
        frames: u32,
    },
    /// Choose image files to import as image parts (File > Import Images).
    ImportImages,
    /// Choose a folder whose PNG images to import as image parts (File > Import Image Folder).
    ImportImageFolder,
    /// Choose a PSD file to import, a part per layer (File > Import PSD).
    ImportPsd,
    /// Import this PSD file, a part per layer.
    ImportPsdFrom(PathBuf),
    /// Import these image files or folders as image parts (chosen in the dialog, or dropped on
    /// the canvas).
    ImportImagesFrom(Vec<PathBuf>),
    /// Choose image files to add to an image part (its other mouths, hands, blinks).
    AddPartImages(inbetween_shapes::ShapeId),
    /// Add these image files to an image part.
    AddPartImagesFrom(inbetween_shapes::ShapeId, Vec<PathBuf>),
    /// Show File > Export's dialog.
    ShowExport,
    /// Hide it (cancelling an export that runs).
    CloseExport,
    /// Start an export of the document as it is now (on a background thread).
    StartExport(Box<crate::export::job::ExportRequest>),
    /// Stop the running export; it leaves no file.
    CancelExport,
    /// Show a folder in the desktop's file manager.
    OpenFolder(PathBuf),
    /// Onion skins on or off (O).
    ToggleOnionSkins,
    /// Show View > Onion Skin Settings' window.
    ShowOnionSettings,
    /// Bake the selected keys' span (or every track of the selected shapes, or of every shape)
    /// to stepped keys on every N-th frame: 1 on ones, 2 on twos, 3 on threes.
    BakeKeys(u32),
    /// Switch stepped keys back to linear (the selected keys, or every key of the selected
    /// shapes, or of every shape).
    UnbakeKeys,
}

/// What waits behind the unsaved-changes prompt.
#[derive(Clone, Debug, PartialEq)]
pub enum Guarded {
    /// Start a new document.
    New,
    /// Choose a file to open.
    Open,
    /// Open this file.
    OpenPath(PathBuf),
    /// Quit.
    Quit,
}

/// The File menu's conversation with the user: the unsaved-changes prompt, the file dialog, and
/// the last error.
#[derive(Resource, Default, Debug, Clone, PartialEq)]
pub struct FileFlow {
    /// The prompt is showing; this happens after it.
    pub confirm: Option<Guarded>,
    /// A file dialog should open: for opening, or for saving (then going on with the guarded action).
    pub dialog: Option<FileDialogRequest>,
    /// An error to show.
    pub error: Option<String>,
}

/// What a file dialog is for.
#[derive(Clone, Debug, PartialEq)]
pub enum FileDialogRequest {
    /// Pick a document to open.
    Open,
    /// Pick where to save, then do this.
    SaveAs(Option<Guarded>),
    /// Pick image files to import.
    ImportImages,
    /// Pick a folder whose images to import.
    ImportImageFolder,
    /// Pick a PSD file to import.
    ImportPsd,
    /// Pick images to add to an image part.
    AddPartImages(inbetween_shapes::ShapeId),
}

/// The tools in the tool box.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Tool {
    /// Select, move, scale, rotate; Alt+drag the pivot marker to move the pivot.
    #[default]
    Select,
    /// Draw rectangles (quads).
    Rectangle,
    /// Draw ellipses.
    Ellipse,
    /// Drag a quad's vertices.
    Vertex,
    /// Click a shape to give it the current fill colour.
    Fill,
    /// Click a parent, then a child, to link them with a joint (Alt-click a child to unlink it).
    Joint,
    /// Drag an end effector; its chain of joints follows (inverse kinematics).
    IkHandle,
}

impl Tool {
    /// Every tool, in tool-box order.
    pub const ALL: [Tool; 7] = [
        Tool::Select,
        Tool::Rectangle,
        Tool::Ellipse,
        Tool::Vertex,
        Tool::Fill,
        Tool::Joint,
        Tool::IkHandle,
    ];

    /// The name shown in tooltips.
    pub fn name(self) -> &'static str {
        match self {
            Tool::Select => "Select and transform",
            Tool::Rectangle => "Rectangle",
            Tool::Ellipse => "Ellipse",
            Tool::Vertex => "Edit vertices",
            Tool::Fill => "Fill colour",
            Tool::Joint => "Link joints",
            Tool::IkHandle => "IK handle",
        }
    }

    /// How to use the tool, for the status line.
    pub fn hint(self) -> &'static str {
        match self {
            Tool::Select => {
                "Drag to move; handles scale (Shift: aspect, Alt: centre) and rotate \
                 (Shift: 15°); Alt+drag the pivot marker to move the pivot"
            }
            Tool::Rectangle | Tool::Ellipse => "Drag to draw",
            Tool::Vertex => "Drag a vertex of the selected quad",
            Tool::Fill => "Click a shape to give it the fill colour",
            Tool::Joint => "Click a parent, then a child; Alt-click a child to unlink it",
            Tool::IkHandle => "Drag an end effector; its chain follows",
        }
    }
}
