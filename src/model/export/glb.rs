//! The GLB container: a 12-byte header, the JSON chunk padded with spaces, the BIN chunk padded
//! with zeros, every chunk 4-byte aligned.

use super::document::Document;

const MAGIC: u32 = 0x4654_6C67; // "glTF"
const VERSION: u32 = 2;
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// The document as one GLB file's bytes.
pub fn to_glb(doc: &Document) -> Vec<u8> {
    let mut json = serde_json::to_vec(&doc.json).expect("a serde_json::Value always serialises");
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let bin_len = doc.bin.len().next_multiple_of(4);
    let total = 12 + 8 + json.len() + if bin_len > 0 { 8 + bin_len } else { 0 };
    let mut out = Vec::with_capacity(total);
    for word in [MAGIC, VERSION, total as u32, json.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json);
    if bin_len > 0 {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&doc.bin);
        out.resize(total, 0);
    }
    out
}
