//! The GLB container: a 12-byte header, the JSON chunk padded with spaces, the BIN chunk padded
//! with zeros, every chunk 4-byte aligned.

use super::document::Document;

const MAGIC: u32 = 0x4654_6C67; // "glTF"
const VERSION: u32 = 2;
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// Everything before the BIN chunk's data: file header, JSON chunk, BIN chunk header. The BIN
/// data that follows is `doc.chunks` (already padded to 4 bytes).
pub fn glb_head(doc: &Document) -> Vec<u8> {
    glb_head_of(&doc.json, doc.bin_len())
}

/// [`glb_head`] of a document given as its JSON and the length of its buffer (a multiple of 4),
/// for a buffer written elsewhere.
pub(crate) fn glb_head_of(json: &serde_json::Value, bin_len: usize) -> Vec<u8> {
    let mut json = serde_json::to_vec(json).expect("a serde_json::Value always serialises");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let bin_chunk = if bin_len > 0 { 8 + bin_len } else { 0 };
    let total = 12 + 8 + json.len() + bin_chunk;
    let mut out = Vec::with_capacity(12 + 8 + json.len() + 8);
    for word in [MAGIC, VERSION, total as u32, json.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json);
    if bin_len > 0 {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
    }
    out
}

/// The document as one GLB file's bytes (in memory; files are written from the parts).
pub fn to_glb(doc: &Document) -> Vec<u8> {
    let head = glb_head(doc);
    let mut out = Vec::with_capacity(head.len() + doc.bin_len());
    out.extend_from_slice(&head);
    for c in &doc.chunks {
        out.extend_from_slice(c);
    }
    out
}
