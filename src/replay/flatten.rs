//! Flattening a protobuf message, decoded from the descriptor embedded in
//! its recording (prost-reflect), into numeric fields named by path:
//! `displacement`, `q[3]`, `wheels\[1\].force`, `gains[key]` (map entries, in
//! key order).
//!
//! Numeric means `double`, `float`, every integer type, `bool` (0 or 1) and
//! enums (their number); 64-bit integers above 2⁵³ lose precision as `f64`.
//! Strings are collected separately ([`Flattener::texts`]) for one-message
//! channels such as `/run/summary`; bytes are ignored. Fields with presence
//! (message fields, `optional`, `oneof` members) appear only when set; proto3
//! scalars without presence always appear (their default when absent on the
//! wire), as a reader of the schema would see them.
//!
//! Paths are built only when a message's *shape* (the lengths of its
//! repeated fields and which optional fields are set) is new; messages of a
//! known shape reuse its column map, so flattening allocates only the
//! decoded message and the output row.
//!
//! Not for: reading files ([`crate::mcap_read`]) or deciding what to compare.

use std::collections::HashMap;
use std::fmt::Write as _;

use prost_reflect::{
    DescriptorPool, DynamicMessage, FieldDescriptor, Kind, MapKey, MessageDescriptor,
    ReflectMessage, Value,
};

use super::tolerance::Glob;
use crate::mcap_read::SchemaRecord;

/// The message type of a protobuf schema record: its `FileDescriptorSet`
/// decoded and the message named by the record looked up.
///
/// # Errors
/// A description of why the schema is unusable (not a descriptor set, or
/// no message of that name in it).
pub fn message_descriptor(schema: &SchemaRecord) -> Result<MessageDescriptor, String> {
    let pool = decode_pool(&schema.data)?;
    pool.get_message_by_name(&schema.name).ok_or_else(|| {
        format!(
            "its FileDescriptorSet defines no message named {:?}",
            schema.name
        )
    })
}

/// A `FileDescriptorSet` decoded into a pool. prost-reflect 0.16 can panic
/// on some malformed sets (an index out of bounds while it labels the
/// error, found by the `mcap` fuzz target): the panic is caught, with the
/// panic hook silenced meanwhile, and reported as an unusable schema.
fn decode_pool(data: &[u8]) -> Result<DescriptorPool, String> {
    let invalid =
        |e: &dyn std::fmt::Display| format!("not a valid protobuf FileDescriptorSet ({e})");
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let decoded = std::panic::catch_unwind(|| DescriptorPool::decode(data));
    std::panic::set_hook(hook);
    match decoded {
        Ok(Ok(pool)) => Ok(pool),
        Ok(Err(e)) => Err(invalid(&e)),
        Err(_) => Err(invalid(&"its descriptors are inconsistent")),
    }
}

/// The fields of one topic, shared by both recordings: path ↔ column, and
/// in which recording each path was seen. Paths not selected by the field
/// globs get no column.
#[derive(Debug, Default)]
pub struct FieldTable {
    names: Vec<String>,
    ids: HashMap<String, usize>,
    seen: Vec<[bool; 2]>,
    select: Vec<Glob>,
    /// Paths seen but not selected (for the nearest name to a glob that
    /// selects nothing).
    unselected: std::collections::BTreeSet<String>,
}

impl FieldTable {
    /// An empty table keeping only paths that match one of `select` (all
    /// paths if it is empty).
    pub fn new(select: Vec<Glob>) -> Self {
        Self {
            select,
            ..Self::default()
        }
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no columns.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Path of column `id` (`None` if there is no such column).
    pub fn name(&self, id: usize) -> Option<&str> {
        self.names.get(id).map(String::as_str)
    }

    /// Whether recording `side` (0 = a, 1 = b) has had column `id`.
    pub fn seen(&self, id: usize, side: usize) -> bool {
        self.seen
            .get(id)
            .and_then(|s| s.get(side))
            .copied()
            .unwrap_or(false)
    }

    /// Every path seen, selected or not.
    pub fn all_paths(&self) -> impl Iterator<Item = &str> {
        self.names
            .iter()
            .map(String::as_str)
            .chain(self.unselected.iter().map(String::as_str))
    }

    /// The column of `path` seen in recording `side`, created if new; `None`
    /// if the path is not selected.
    fn register(&mut self, path: &str, side: usize) -> Option<usize> {
        let id = match self.ids.get(path) {
            Some(&id) => id,
            None => {
                if !self.select.is_empty() && !self.select.iter().any(|g| g.matches(path)) {
                    if !self.unselected.contains(path) {
                        self.unselected.insert(path.to_owned());
                    }
                    return None;
                }
                self.names.push(path.to_owned());
                self.seen.push([false; 2]);
                self.ids.insert(path.to_owned(), self.names.len() - 1);
                self.names.len() - 1
            }
        };
        self.seen[id][side] = true;
        Some(id)
    }
}

/// Turns encoded messages of one channel of one recording into rows of
/// [`FieldTable`] columns.
#[derive(Debug)]
pub struct Flattener {
    descriptor: MessageDescriptor,
    side: usize,
    /// Known shapes: (shape signature, column of each numeric value in walk order).
    layouts: Vec<(Vec<u32>, Vec<Option<usize>>)>,
    /// Scratch: the current message's signature and values.
    signature: Vec<u32>,
    values: Vec<f64>,
    path: String,
    /// Text fields of the last message, if collected.
    texts: Option<Vec<(String, String)>>,
    /// The message type's identity fields ([`IDENTITY_FIELDS`]) and their
    /// values in the last message.
    identity_fields: Vec<FieldDescriptor>,
    identity: String,
}

/// Top-level string fields that name what a message is about (a frame, an
/// entity, a probe): messages of one topic at the same log time are paired
/// by their values (see [`Flattener::identity`]).
pub const IDENTITY_FIELDS: [&str; 4] = ["child_frame_id", "frame_id", "id", "name"];

impl Flattener {
    /// A flattener for messages of type `descriptor` from recording `side`
    /// (0 = a, 1 = b). With `texts`, string fields are kept too.
    pub fn new(descriptor: MessageDescriptor, side: usize, texts: bool) -> Self {
        Self {
            side,
            layouts: Vec::new(),
            signature: Vec::new(),
            values: Vec::new(),
            path: String::new(),
            texts: texts.then(Vec::new),
            identity_fields: descriptor_identity(&descriptor),
            identity: String::new(),
            descriptor,
        }
    }

    /// Full name of the message type.
    pub fn type_name(&self) -> &str {
        self.descriptor.full_name()
    }

    /// Decodes `data` and returns its numeric fields as a row indexed by the
    /// columns of `table` (`None` where the message lacks a column).
    ///
    /// # Errors
    /// prost-reflect's reason if `data` does not decode as the message type.
    pub fn flatten(
        &mut self,
        data: &[u8],
        table: &mut FieldTable,
    ) -> Result<Vec<Option<f64>>, String> {
        let message =
            DynamicMessage::decode(self.descriptor.clone(), data).map_err(|e| e.to_string())?;
        self.signature.clear();
        self.values.clear();
        self.path.clear();
        self.identity.clear();
        for field in &self.identity_fields {
            if let Value::String(v) = message.get_field(field).as_ref() {
                self.identity.push_str(v);
            }
            self.identity.push('\u{1f}');
        }
        if let Some(texts) = self.texts.as_mut() {
            texts.clear();
        }
        let mut walk = Walk {
            signature: &mut self.signature,
            values: &mut self.values,
            path: &mut self.path,
            names: None,
            texts: self.texts.as_mut(),
        };
        walk.message(&message);
        let layout = match self
            .layouts
            .iter()
            .position(|(signature, _)| *signature == self.signature)
        {
            Some(i) => i,
            None => {
                // A new shape: walk again naming every value.
                let mut names = Vec::with_capacity(self.values.len());
                let (mut signature, mut values, mut path) = (Vec::new(), Vec::new(), String::new());
                Walk {
                    signature: &mut signature,
                    values: &mut values,
                    path: &mut path,
                    names: Some(&mut names),
                    texts: None,
                }
                .message(&message);
                let columns = names
                    .iter()
                    .map(|name| table.register(name, self.side))
                    .collect();
                self.layouts.push((signature, columns));
                self.layouts.len() - 1
            }
        };
        let mut row = vec![None; table.len()];
        for (value, column) in self.values.iter().zip(&self.layouts[layout].1) {
            if let Some(c) = column {
                row[*c] = Some(*value);
            }
        }
        Ok(row)
    }

    /// String fields (path, value) of the last message flattened, if this
    /// flattener collects them.
    pub fn texts(&self) -> Option<&[(String, String)]> {
        self.texts.as_deref()
    }

    /// The identity of the last message flattened: the values of its type's
    /// [`IDENTITY_FIELDS`] (empty if it has none), so that `/tf` transforms
    /// of two vehicles at one log time are told apart by `child_frame_id`.
    pub fn identity(&self) -> &str {
        &self.identity
    }
}

/// The [`IDENTITY_FIELDS`] that `descriptor` has as singular strings.
fn descriptor_identity(descriptor: &MessageDescriptor) -> Vec<FieldDescriptor> {
    IDENTITY_FIELDS
        .iter()
        .filter_map(|name| descriptor.get_field_by_name(name))
        .filter(|f| !f.is_list() && !f.is_map() && f.kind() == Kind::String)
        .collect()
}

/// One traversal of a message, in descriptor field order.
struct Walk<'a> {
    signature: &'a mut Vec<u32>,
    values: &'a mut Vec<f64>,
    path: &'a mut String,
    /// When naming: the path of each value pushed.
    names: Option<&'a mut Vec<String>>,
    texts: Option<&'a mut Vec<(String, String)>>,
}

impl Walk<'_> {
    fn message(&mut self, message: &DynamicMessage) {
        // Paths are only built when something needs them (naming a new shape,
        // collecting texts): the common pass pushes numbers only.
        let named = self.names.is_some() || self.texts.is_some();
        for field in message.descriptor().fields() {
            let base = self.path.len();
            if named {
                if !self.path.is_empty() {
                    self.path.push('.');
                }
                self.path.push_str(field.name());
            }
            let value = message.get_field(&field);
            if field.is_list() || field.is_map() {
                self.value(&value);
            } else if field.supports_presence() {
                let set = message.has_field(&field);
                self.signature.push(u32::from(set));
                if set {
                    self.value(&value);
                }
            } else {
                self.value(&value);
            }
            self.path.truncate(base);
        }
    }

    fn value(&mut self, value: &Value) {
        let number = match value {
            Value::F64(v) => *v,
            Value::F32(v) => f64::from(*v),
            Value::I32(v) | Value::EnumNumber(v) => f64::from(*v),
            Value::U32(v) => f64::from(*v),
            // Exact below 2^53; documented at the module level.
            Value::I64(v) => *v as f64,
            Value::U64(v) => *v as f64,
            Value::Bool(v) => f64::from(u8::from(*v)),
            Value::Message(m) => return self.message(m),
            Value::String(s) => {
                if let Some(texts) = self.texts.as_mut() {
                    texts.push((self.path.clone(), s.clone()));
                }
                return;
            }
            Value::Bytes(_) => return,
            Value::List(items) => {
                self.signature.push(items.len() as u32);
                let named = self.names.is_some() || self.texts.is_some();
                for (i, item) in items.iter().enumerate() {
                    let base = self.path.len();
                    if named {
                        // Writing into a String cannot fail.
                        let _ = write!(self.path, "[{i}]");
                    }
                    self.value(item);
                    self.path.truncate(base);
                }
                return;
            }
            Value::Map(map) => {
                let mut entries: Vec<(String, &Value)> =
                    map.iter().map(|(k, v)| (map_key(k), v)).collect();
                entries.sort_by(|a, b| a.0.cmp(&b.0));
                self.signature.push(entries.len() as u32);
                for (key, item) in entries {
                    self.signature.push(fnv1a(&key));
                    let base = self.path.len();
                    let _ = write!(self.path, "[{key}]");
                    self.value(item);
                    self.path.truncate(base);
                }
                return;
            }
        };
        self.values.push(number);
        if let Some(names) = self.names.as_mut() {
            names.push(self.path.clone());
        }
    }
}

/// A map key as it appears in a path.
fn map_key(key: &MapKey) -> String {
    match key {
        MapKey::Bool(v) => v.to_string(),
        MapKey::I32(v) => v.to_string(),
        MapKey::I64(v) => v.to_string(),
        MapKey::U32(v) => v.to_string(),
        MapKey::U64(v) => v.to_string(),
        MapKey::String(v) => v.clone(),
    }
}

/// 32-bit FNV-1a hash of a map key, so that maps with other keys get another
/// shape signature.
fn fnv1a(text: &str) -> u32 {
    text.bytes().fold(0x811c_9dc5_u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}
