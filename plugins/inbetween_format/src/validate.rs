//! The rules a parsed document must follow, checked all at once so that `inbetween check` can
//! list every problem: unique ids, parents that exist, no cycles, bounded nesting, sorted finite
//! keys, finite bounded numbers, capped sizes, IK chains that follow the hierarchy.
//!
//! Linear in the size of the document (hash maps keyed by id, one walk per parent chain with
//! memoised depths), so hostile files fail fast.

use std::collections::HashMap;
use std::fmt;

use inbetween_curves::timing::TimingError;
use thiserror::Error;

use crate::file::Limits;
use crate::schema::*;

/// Where in the document a [`Problem`] is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Place {
    /// The document header (page size, fps, frames) or the document as a whole.
    Document,
    /// The shape with this id.
    Shape(u64),
    /// A track; `key` is the index of the key (in the file's order) when one key is at fault.
    Track {
        /// Index of the track in `tracks`.
        index: usize,
        /// The animated shape's id.
        shape: u64,
        /// The channel.
        channel: Channel,
        /// Index of the key, if the problem is one key.
        key: Option<usize>,
    },
    /// The IK chain with this index in `ik`.
    Ik(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Document => write!(f, "document"),
            Place::Shape(id) => write!(f, "shape {id}"),
            Place::Track {
                index,
                shape,
                channel,
                key,
            } => {
                write!(f, "track {index} ({channel:?} of shape {shape})")?;
                if let Some(key) = key {
                    write!(f, " key {key}")?;
                }
                Ok(())
            }
            Place::Ik(index) => write!(f, "IK chain {index}"),
        }
    }
}

/// A number as the file holds it, for messages: integers are shown in full (not rounded
/// through `f32`: `4294967295` stays `4294967295`), floats in their shortest round-trip form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Number {
    /// A float field.
    Float(f32),
    /// An integer field.
    Integer(u64),
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Number::Float(v) => write!(f, "{v}"),
            Number::Integer(v) => write!(f, "{v}"),
        }
    }
}

impl From<f32> for Number {
    fn from(v: f32) -> Self {
        Number::Float(v)
    }
}

impl From<u32> for Number {
    fn from(v: u32) -> Self {
        Number::Integer(v.into())
    }
}

/// What is wrong.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ProblemKind {
    /// A number is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NotFinite {
        /// Which number.
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// A number is finite but not allowed (too large, negative, zero, min above max, ...).
    #[error("{field} = {value}: {rule}")]
    OutOfRange {
        /// Which number.
        field: &'static str,
        /// Its value, as in the file.
        value: Number,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// Several shapes share an id.
    #[error("the id is used by {count} shapes")]
    DuplicateId {
        /// How many shapes use it.
        count: usize,
    },
    /// The parent id names no shape.
    #[error("parent {parent} does not exist")]
    MissingParent {
        /// The missing id.
        parent: u64,
    },
    /// Following parents from this shape comes back to it.
    #[error("its parent chain is a cycle: {}", format_ids(.members))]
    Cycle {
        /// The ids on the cycle, starting at this shape.
        members: Vec<u64>,
    },
    /// The shape is nested deeper than [`Limits::max_depth`] (reported once per chain, at the
    /// first shape past the limit).
    #[error("nested more than {limit} levels deep")]
    TooDeep {
        /// The limit.
        limit: usize,
    },
    /// A string is longer than allowed.
    #[error("{what} is {len} bytes long; the limit is {limit}")]
    TooLong {
        /// Which string.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The limit.
        limit: usize,
    },
    /// A list is longer than allowed.
    #[error("{count} {what}; the limit is {limit}")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// How many there are.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// A key's timing is unusable for another reason than a non-finite parameter (those are
    /// [`ProblemKind::NotFinite`] with the field `"timing"`): a `Steps` count out of range.
    #[error("timing: {0}")]
    Timing(TimingError),
    /// A key's frame is not after the previous key's.
    #[error("frame {frame} is not after the previous key's frame {previous}")]
    UnsortedKey {
        /// This key's frame.
        frame: u32,
        /// The previous key's frame.
        previous: u32,
    },
    /// A speed graph has no keys, a negative speed or a time before the previous key's.
    #[error("speed graph key {index}: {rule}")]
    SpeedGraph {
        /// Index of the speed key (0 for an empty graph).
        index: usize,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// Two tracks animate the same channel of the same shape.
    #[error("another track already animates this channel")]
    DuplicateTrack,
    /// A shape referred to does not exist.
    #[error("{role} {id} does not exist")]
    MissingShape {
        /// What the reference is (`"shape"`, `"root"`, `"effector"`, `"target"`).
        role: &'static str,
        /// The missing id.
        id: u64,
    },
    /// Bezier/Hermite handles do not match the keys.
    #[error("{count} handle pairs for {keys} keys (want none or one per key)")]
    HandleCount {
        /// Number of handle pairs.
        count: usize,
        /// Number of keys.
        keys: usize,
    },
    /// The keyframe crate refused the track when it was spawned.
    #[error("refused by the keyframe tracks: {reason}")]
    Rejected {
        /// Its reason.
        reason: String,
    },
    /// An IK chain's effector is not below its root.
    #[error("effector {effector} is not a descendant of root {root}")]
    NotDescendant {
        /// The root.
        root: u64,
        /// The effector.
        effector: u64,
    },
    /// An IK chain's target is one of its own joints.
    #[error("target {target} is part of the chain")]
    TargetInChain {
        /// The target.
        target: u64,
    },
}

fn format_ids(ids: &[u64]) -> String {
    let mut s = String::new();
    for id in ids.iter().take(16) {
        s.push_str(&id.to_string());
        s.push_str(" -> ");
    }
    if ids.len() > 16 {
        s.push_str("... -> ");
    }
    match ids.first() {
        Some(first) => s.push_str(&first.to_string()),
        None => s.push_str("(empty)"),
    }
    s
}

/// One thing wrong with a document: where, and what.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{place}: {kind}")]
pub struct Problem {
    /// Where.
    pub place: Place,
    /// What.
    pub kind: ProblemKind,
}

impl SceneFile {
    /// Checks every rule with [`Limits::DEFAULT`] and lists every problem found.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        self.validate_with(&Limits::DEFAULT)
    }

    /// [`SceneFile::validate`] with other caps.
    pub fn validate_with(&self, limits: &Limits) -> Result<(), Vec<Problem>> {
        let mut v = Validator {
            limits,
            problems: Vec::new(),
        };
        v.document(self);
        if v.problems.is_empty() {
            Ok(())
        } else {
            Err(v.problems)
        }
    }
}

/// The numbers of a key's value, for the finiteness checks.
trait KeyFloats {
    fn floats(&self) -> &[f32];
}

impl KeyFloats for f32 {
    fn floats(&self) -> &[f32] {
        std::slice::from_ref(self)
    }
}

impl<const N: usize> KeyFloats for [f32; N] {
    fn floats(&self) -> &[f32] {
        self
    }
}

impl KeyFloats for [[f32; 2]; 4] {
    fn floats(&self) -> &[f32] {
        self.as_flattened()
    }
}

/// Tracks from which [`content_problems`] uses two threads.
const PARALLEL_TRACKS: usize = 1024;

/// The problems inside each track (not the references between tracks and shapes), with the
/// track's index, in track order.
fn content_problems(limits: &Limits, tracks: &[TrackRecord]) -> Vec<(usize, Problem)> {
    let check = |first: usize, tracks: &[TrackRecord]| {
        let mut out = Vec::new();
        let mut v = Validator {
            limits,
            problems: Vec::new(),
        };
        for (i, track) in tracks.iter().enumerate() {
            v.track_content(first + i, track);
            out.extend(v.problems.drain(..).map(|p| (first + i, p)));
        }
        out
    };
    if tracks.len() < PARALLEL_TRACKS {
        return check(0, tracks);
    }
    let (a, b) = tracks.split_at(tracks.len() / 2);
    let (mut out, rest) = crate::parallel::join(|| check(0, a), || check(a.len(), b));
    out.extend(rest);
    out
}

struct Validator<'a> {
    limits: &'a Limits,
    problems: Vec<Problem>,
}

const UNSET: u32 = u32::MAX;
const VISITING: u32 = u32::MAX - 1;
const BROKEN: u32 = u32::MAX - 2;

impl Validator<'_> {
    fn push(&mut self, place: Place, kind: ProblemKind) {
        self.problems.push(Problem { place, kind });
    }

    fn num(&mut self, place: &Place, field: &'static str, value: f32) {
        if !value.is_finite() {
            self.push(*place, ProblemKind::NotFinite { field, value });
        } else if value.abs() > self.limits.max_abs {
            self.push(
                *place,
                ProblemKind::OutOfRange {
                    field,
                    value: value.into(),
                    rule: "beyond the largest magnitude allowed (1e9)",
                },
            );
        }
    }

    fn nums(&mut self, place: &Place, field: &'static str, values: &[f32]) {
        for &v in values {
            self.num(place, field, v);
        }
    }

    fn count(&mut self, place: Place, what: &'static str, count: usize, limit: usize) -> bool {
        if count > limit {
            self.push(place, ProblemKind::TooMany { what, count, limit });
            false
        } else {
            true
        }
    }

    fn document(&mut self, doc: &SceneFile) {
        let d = Place::Document;
        self.nums(&d, "page_size", &doc.page_size);
        for (i, &v) in doc.page_size.iter().enumerate() {
            if v.is_finite() && v <= 0.0 {
                let field = if i == 0 { "page width" } else { "page height" };
                self.push(
                    d,
                    ProblemKind::OutOfRange {
                        field,
                        value: v.into(),
                        rule: "must be positive",
                    },
                );
            }
        }
        if !FPS_RANGE.contains(&doc.fps) {
            self.push(
                d,
                ProblemKind::OutOfRange {
                    field: "fps",
                    value: doc.fps.into(),
                    rule: "must be a whole number in 1..=240",
                },
            );
        }
        if doc.frames == 0 {
            self.push(
                d,
                ProblemKind::OutOfRange {
                    field: "frames",
                    value: Number::Integer(0),
                    rule: "must be at least 1",
                },
            );
        }
        let shapes_ok = self.count(d, "shapes", doc.shapes.len(), self.limits.max_shapes);
        let tracks_ok = self.count(d, "tracks", doc.tracks.len(), self.limits.max_tracks);
        let ik_ok = self.count(d, "IK chains", doc.ik.len(), self.limits.max_ik_chains);
        if !(shapes_ok && tracks_ok && ik_ok) {
            // Don't spend time on the contents of an oversized document.
            return;
        }

        // Ids: first occurrence wins for lookups; duplicates are reported once per id.
        let mut index: HashMap<u64, usize> = HashMap::with_capacity(doc.shapes.len());
        let mut dup_counts: HashMap<u64, usize> = HashMap::new();
        for (i, s) in doc.shapes.iter().enumerate() {
            if index.insert(s.id, i).is_some() {
                *dup_counts.entry(s.id).or_insert(1) += 1;
            }
            // Keep the first index.
            if let Some(first) = index.get_mut(&s.id) {
                *first = (*first).min(i);
            }
        }
        let mut dups: Vec<_> = dup_counts.into_iter().collect();
        dups.sort_unstable();
        for (id, count) in dups {
            self.push(Place::Shape(id), ProblemKind::DuplicateId { count });
        }

        for s in &doc.shapes {
            self.shape(s);
        }
        let parents = self.hierarchy(doc, &index);
        self.tracks(doc, &index);
        self.ik(doc, &index, &parents);
    }

    fn shape(&mut self, s: &ShapeRecord) {
        let p = Place::Shape(s.id);
        if s.name.len() > self.limits.max_name_bytes {
            self.push(
                p,
                ProblemKind::TooLong {
                    what: "name",
                    len: s.name.len(),
                    limit: self.limits.max_name_bytes,
                },
            );
        }
        let t = &s.transform;
        self.nums(&p, "translation", &t.translation);
        self.num(&p, "z", t.z);
        self.num(&p, "rotation", t.rotation);
        self.nums(&p, "scale", &t.scale);
        match &s.geometry {
            Geometry::Quad { vertices } => {
                for v in vertices {
                    self.nums(&p, "vertex", v);
                }
            }
            Geometry::Ellipse { center, radii } => {
                self.nums(&p, "ellipse center", center);
                self.nums(&p, "ellipse radii", radii);
            }
        }
        self.fill(&p, &s.fill);
        if let Some(joint) = &s.joint {
            self.joint(&p, joint);
        }
    }

    fn fill(&mut self, p: &Place, fill: &[f32; 4]) {
        for &c in fill {
            if !c.is_finite() {
                self.push(
                    *p,
                    ProblemKind::NotFinite {
                        field: "fill",
                        value: c,
                    },
                );
            } else if !(0.0..=1.0).contains(&c) {
                self.push(
                    *p,
                    ProblemKind::OutOfRange {
                        field: "fill",
                        value: c.into(),
                        rule: "colour components are in [0, 1]",
                    },
                );
            }
        }
    }

    fn limits_pair(&mut self, p: &Place, field: &'static str, [lo, hi]: [f32; 2]) {
        self.nums(p, field, &[lo, hi]);
        if lo.is_finite() && hi.is_finite() && lo > hi {
            self.push(
                *p,
                ProblemKind::OutOfRange {
                    field,
                    value: lo.into(),
                    rule: "the minimum is above the maximum",
                },
            );
        }
    }

    fn joint(&mut self, p: &Place, joint: &JointRecord) {
        match joint {
            JointRecord::Revolute { limits } => {
                if let Some(limits) = limits {
                    self.limits_pair(p, "revolute limits", *limits);
                }
            }
            JointRecord::Prismatic { axis, limits } => {
                self.nums(p, "prismatic axis", axis);
                if axis.iter().all(|a| a.is_finite()) && axis[0] == 0.0 && axis[1] == 0.0 {
                    self.push(
                        *p,
                        ProblemKind::OutOfRange {
                            field: "prismatic axis",
                            value: Number::Float(0.0),
                            rule: "must not be zero",
                        },
                    );
                }
                self.limits_pair(p, "prismatic limits", *limits);
            }
        }
    }

    /// Parents, cycles and depth. Returns each shape's parent index (`None` for top-level
    /// shapes, missing parents and shapes on or above a cycle).
    fn hierarchy(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>) -> Vec<Option<usize>> {
        let n = doc.shapes.len();
        let mut parent: Vec<Option<usize>> = Vec::with_capacity(n);
        for s in &doc.shapes {
            parent.push(match s.parent {
                None => None,
                Some(pid) => match index.get(&pid) {
                    Some(&i) => Some(i),
                    None => {
                        self.push(
                            Place::Shape(s.id),
                            ProblemKind::MissingParent { parent: pid },
                        );
                        None
                    }
                },
            });
        }
        let mut depth = vec![UNSET; n];
        let mut path: Vec<usize> = Vec::new();
        for start in 0..n {
            if depth[start] != UNSET {
                continue;
            }
            path.clear();
            let mut cur = start;
            // The depth of the last node on `path`, or BROKEN.
            let last_depth = loop {
                match depth[cur] {
                    UNSET => {
                        depth[cur] = VISITING;
                        path.push(cur);
                        match parent[cur] {
                            None => break 0,
                            Some(p) => cur = p,
                        }
                    }
                    VISITING => {
                        let at = path.iter().position(|&i| i == cur).unwrap_or(0);
                        let members: Vec<u64> =
                            path[at..].iter().map(|&i| doc.shapes[i].id).collect();
                        let first = members.iter().copied().min().unwrap_or(0);
                        let rot = members.iter().position(|&m| m == first).unwrap_or(0);
                        let mut members = members;
                        members.rotate_left(rot);
                        self.push(Place::Shape(first), ProblemKind::Cycle { members });
                        break BROKEN;
                    }
                    BROKEN => break BROKEN,
                    d => break d + 1,
                }
            };
            if last_depth == BROKEN {
                for &i in &path {
                    depth[i] = BROKEN;
                }
                continue;
            }
            let mut d = last_depth;
            for &i in path.iter().rev() {
                depth[i] = d;
                if d as usize == self.limits.max_depth + 1 {
                    self.push(
                        Place::Shape(doc.shapes[i].id),
                        ProblemKind::TooDeep {
                            limit: self.limits.max_depth,
                        },
                    );
                }
                d = d.saturating_add(1).min(BROKEN - 1);
            }
        }
        for (i, p) in parent.iter_mut().enumerate() {
            if depth[i] == BROKEN {
                *p = None;
            }
        }
        parent
    }

    fn keys<T: KeyFloats>(&mut self, place: &Place, keys: &[Key<T>]) {
        if !self.count(*place, "keys", keys.len(), self.limits.max_keys_per_track) {
            return;
        }
        let mut previous: Option<u32> = None;
        // Keys mostly repeat a timing; an ease is checked by sampling it, so check each one once.
        let mut finite_timing = Timing::Linear;
        for (k, key) in keys.iter().enumerate() {
            let at = match *place {
                Place::Track {
                    index,
                    shape,
                    channel,
                    ..
                } => Place::Track {
                    index,
                    shape,
                    channel,
                    key: Some(k),
                },
                other => other,
            };
            self.nums(&at, "value", key.value.floats());
            if key.timing != finite_timing {
                match key.timing.check() {
                    Ok(()) => finite_timing = key.timing,
                    Err(TimingError::NotFinite) => self.push(
                        at,
                        ProblemKind::NotFinite {
                            field: "timing",
                            value: f32::NAN,
                        },
                    ),
                    Err(error) => self.push(at, ProblemKind::Timing(error)),
                }
            }
            if let Some(prev) = previous
                && key.frame <= prev
            {
                self.push(
                    at,
                    ProblemKind::UnsortedKey {
                        frame: key.frame,
                        previous: prev,
                    },
                );
            }
            previous = Some(key.frame);
        }
    }

    fn speed_graph(&mut self, place: &Place, keys: &[SpeedKey]) {
        if !self.count(
            *place,
            "speed keys",
            keys.len(),
            self.limits.max_keys_per_track,
        ) {
            return;
        }
        if keys.is_empty() {
            self.push(
                *place,
                ProblemKind::SpeedGraph {
                    index: 0,
                    rule: "a speed graph needs at least one key",
                },
            );
        }
        for (i, k) in keys.iter().enumerate() {
            self.num(place, "speed key time", k.time);
            self.num(place, "speed", k.speed);
            if k.speed < 0.0 {
                self.push(
                    *place,
                    ProblemKind::SpeedGraph {
                        index: i,
                        rule: "the speed is negative",
                    },
                );
            }
            if i > 0 && k.time < keys[i - 1].time {
                self.push(
                    *place,
                    ProblemKind::SpeedGraph {
                        index: i,
                        rule: "the time is before the previous key's",
                    },
                );
            }
        }
    }

    fn tracks(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>) {
        // What a track holds is checked on two threads for long documents (keys are most of
        // the work); the problems are then listed in track order as one pass would.
        let mut content = content_problems(self.limits, &doc.tracks)
            .into_iter()
            .peekable();
        let mut seen: HashMap<(u64, Channel), usize> = HashMap::with_capacity(doc.tracks.len());
        for (i, track) in doc.tracks.iter().enumerate() {
            let (shape, channel) = (track.shape(), track.channel());
            let place = Place::Track {
                index: i,
                shape,
                channel,
                key: None,
            };
            if !index.contains_key(&shape) {
                self.push(
                    place,
                    ProblemKind::MissingShape {
                        role: "shape",
                        id: shape,
                    },
                );
            }
            if seen.insert((shape, channel), i).is_some() {
                self.push(place, ProblemKind::DuplicateTrack);
            }
            while let Some((_, problem)) = content.next_if(|(t, _)| *t == i) {
                self.problems.push(problem);
            }
        }
    }

    /// The keys, path, timing and handles of track `i`.
    fn track_content(&mut self, i: usize, track: &TrackRecord) {
        let (shape, channel) = (track.shape(), track.channel());
        let place = Place::Track {
            index: i,
            shape,
            channel,
            key: None,
        };
        match track {
            TrackRecord::Translation {
                path,
                timing,
                keys,
                handles,
                ..
            } => {
                self.keys(&place, keys);
                if let PathKind::Cardinal { tension } = path {
                    self.num(&place, "tension", *tension);
                }
                if let TimingMode::SpeedGraph(speed) = timing {
                    self.speed_graph(&place, speed);
                }
                if !handles.is_empty() && handles.len() != keys.len() {
                    self.push(
                        place,
                        ProblemKind::HandleCount {
                            count: handles.len(),
                            keys: keys.len(),
                        },
                    );
                }
                for pair in handles {
                    for h in pair {
                        self.nums(&place, "handle", h);
                    }
                }
            }
            TrackRecord::Rotation { keys, .. } => self.keys(&place, keys),
            TrackRecord::Scale { keys, .. } => self.keys(&place, keys),
            TrackRecord::Vertices { keys, .. } => self.keys(&place, keys),
            TrackRecord::Fill { keys, .. } => {
                self.keys(&place, keys);
                for (k, key) in keys.iter().enumerate() {
                    if key
                        .value
                        .iter()
                        .any(|c| c.is_finite() && !(0.0..=1.0).contains(c))
                    {
                        self.push(
                            Place::Track {
                                index: i,
                                shape,
                                channel,
                                key: Some(k),
                            },
                            ProblemKind::OutOfRange {
                                field: "fill",
                                value: key
                                    .value
                                    .iter()
                                    .copied()
                                    .find(|c| !(0.0..=1.0).contains(c))
                                    .unwrap_or(0.0)
                                    .into(),
                                rule: "colour components are in [0, 1]",
                            },
                        );
                    }
                }
            }
        }
    }

    fn ik(&mut self, doc: &SceneFile, index: &HashMap<u64, usize>, parents: &[Option<usize>]) {
        for (i, chain) in doc.ik.iter().enumerate() {
            let place = Place::Ik(i);
            let mut found = [None; 3];
            for (slot, (role, id)) in [
                ("root", chain.root),
                ("effector", chain.effector),
                ("target", chain.target),
            ]
            .into_iter()
            .enumerate()
            {
                found[slot] = index.get(&id).copied();
                if found[slot].is_none() {
                    self.push(place, ProblemKind::MissingShape { role, id });
                }
            }
            self.num(&place, "tolerance", chain.tolerance);
            if chain.tolerance.is_finite() && chain.tolerance <= 0.0 {
                self.push(
                    place,
                    ProblemKind::OutOfRange {
                        field: "tolerance",
                        value: chain.tolerance.into(),
                        rule: "must be positive",
                    },
                );
            }
            if chain.max_iterations > 10_000 {
                self.push(
                    place,
                    ProblemKind::OutOfRange {
                        field: "max_iterations",
                        value: chain.max_iterations.into(),
                        rule: "at most 10000",
                    },
                );
            }
            let [Some(root), Some(effector), Some(target)] = found else {
                continue;
            };
            // Walk up from the effector to the root (bounded: parents has no cycles).
            let mut cur = Some(effector);
            let mut reached = false;
            let mut target_inside = false;
            let mut steps = 0;
            while let Some(c) = cur {
                if c == target {
                    target_inside = true;
                }
                if c == root {
                    reached = true;
                    break;
                }
                steps += 1;
                if steps > self.limits.max_depth + 1 {
                    break;
                }
                cur = parents[c];
            }
            if !reached {
                self.push(
                    place,
                    ProblemKind::NotDescendant {
                        root: chain.root,
                        effector: chain.effector,
                    },
                );
            } else if target_inside {
                self.push(
                    place,
                    ProblemKind::TargetInChain {
                        target: chain.target,
                    },
                );
            }
        }
    }
}
