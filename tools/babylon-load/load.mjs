#!/usr/bin/env node
// Load GLB files with Babylon.js's glTF loader in a NullEngine under Node, as a page would.
//
// Usage: node tools/babylon-load/load.mjs [--max-lods N] FILE.glb...
//   --max-lods N   the MSFT_lod extension's maxLODsToLoad (Babylon's default: 10), counted from
//                  the coarsest level
//
// Each file is loaded twice, each time into a fresh NullEngine and Scene:
// - whole: its bytes handed to AppendSceneAsync as a Uint8Array (pluginExtension ".glb"); the
//   same as a page loading a URL with the default options, which downloads the whole file first.
// - streamed: from its file:// URL with the glTF loader's useRangeRequests, the way Babylon
//   streams MSFT_lod levels from a server: an HTTP Range request for the header and JSON, one for
//   the coarsest level's bytes, then one per finer level once the previous is shown. An
//   XMLHttpRequest stand-in (below) answers those requests from the file, nothing else.
//
// Prints one JSON line per file to stdout:
//   {"file", "bytes", "babylon",  // Babylon's version
//    "ready_ms",          // AppendSceneAsync until it resolves (the scene can be shown)
//    "complete_ms",       // then until loader.whenCompleteAsync(): every MSFT_lod level loaded
//    "ready": {"enabled_meshes", "enabled_triangles"},  // what is enabled when it resolves
//    "msft_lod": null or {"max_lods_to_load",
//        "node_lods_loaded": [{"index", "enabled_meshes", "enabled_triangles"}...]},
//                         // one entry per onNodeLODsLoadedObservable event (index 0: the coarsest
//                         // level), with what is enabled in the scene at that moment
//    "meshes": [{"name", "node", "triangles", "enabled", "lod_levels", "extras"}...],
//                         // every mesh with geometry in the scene once loading completes;
//                         // "node": its glTF node (a primitive's parent Babylon node);
//                         // "lod_levels": mesh.getLODLevels() as [{"distance_or_coverage", "mesh"}];
//                         // "extras": the glTF node's extras, as Babylon keeps them (metadata.gltf)
//    "scene_triangles",   // triangles of the meshes enabled once loading completes: what is drawn
//    "scene_meshes",      // their glTF nodes
//    "lod_switching",     // whether any mesh has LOD levels (addLODLevel): switching by distance or
//                         // screen coverage, set up by the loader
//    "screen_coverage",   // [{"mesh", "use_lod_screen_coverage"}] for each mesh with LOD levels
//    "streamed": {"ready", "msft_lod", "scene_triangles", "scene_meshes", "requests",
//                 "bytes_read"}, // the same load streamed; "ready" and each "node_lods_loaded"
//                                // entry also have "bytes_read": bytes requested until then
//    "warnings": [...]}   // what Babylon logged as a warning or an error
// A file that does not load gets {"file", "error"}.
//
// Exit code: 0 when every file loads, 1 when one does not, 2 on a usage or read error.
//
// The NullEngine never decodes images (its createTexture makes an empty texture of the size it
// was given), so an impostor's PNG textures are not looked at.

import { open, readFile } from 'node:fs/promises';
import { performance } from 'node:perf_hooks';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { resolve } from 'node:path';
import { NullEngine } from '@babylonjs/core/Engines/nullEngine.js';
import { Scene } from '@babylonjs/core/scene.js';
import { AppendSceneAsync, SceneLoader } from '@babylonjs/core/Loading/sceneLoader.js';
import { Logger } from '@babylonjs/core/Misc/logger.js';
import '@babylonjs/loaders/glTF/index.js';

/// Bytes the XMLHttpRequest stand-in has answered with, and how many requests, since the last
/// reset.
const served = { requests: 0, bytes: 0 };

/// Just enough of XMLHttpRequest for Babylon's WebRequest/RequestFile: GET of a file:// URL,
/// with a "Range: bytes=a-b" header answered by a 206 and those bytes.
class FileXMLHttpRequest {
  static DONE = 4;
  constructor() {
    this.readyState = 0;
    this.status = 0;
    this.statusText = '';
    this.response = null;
    this.responseType = '';
    this.responseURL = '';
    this.timeout = 0;
    this.onprogress = null;
    this._headers = {};
    this._listeners = {};
    this._aborted = false;
  }
  get responseText() {
    return typeof this.response === 'string' ? this.response : '';
  }
  open(method, url) {
    this._method = method;
    this._url = url;
    this.readyState = 1;
  }
  setRequestHeader(name, value) {
    this._headers[name.toLowerCase()] = value;
  }
  getResponseHeader() {
    return null;
  }
  addEventListener(type, listener) {
    (this._listeners[type] ??= []).push(listener);
  }
  removeEventListener(type, listener) {
    this._listeners[type] = (this._listeners[type] ?? []).filter((l) => l !== listener);
  }
  abort() {
    this._aborted = true;
  }
  _emit(type, event = {}) {
    for (const l of [...(this._listeners[type] ?? [])]) l.call(this, { type, target: this, ...event });
    if (type === 'progress' && this.onprogress) this.onprogress({ type, target: this, ...event });
  }
  send() {
    (async () => {
      let body;
      try {
        const path = fileURLToPath(this._url);
        const range = /^bytes=(\d+)-(\d+)$/.exec(this._headers.range ?? '');
        if (range) {
          const start = Number(range[1]);
          const length = Number(range[2]) - start + 1;
          const handle = await open(path, 'r');
          try {
            const buffer = Buffer.alloc(length);
            const { bytesRead } = await handle.read(buffer, 0, length, start);
            body = buffer.subarray(0, bytesRead);
          } finally {
            await handle.close();
          }
          this.status = 206;
        } else {
          body = await readFile(path);
          this.status = 200;
        }
        served.requests += 1;
        served.bytes += body.byteLength;
        this.statusText = 'OK';
        const copy = body.buffer.slice(body.byteOffset, body.byteOffset + body.byteLength);
        this.response = this.responseType === 'arraybuffer' ? copy : body.toString('utf8');
      } catch (e) {
        this.status = 404;
        this.statusText = String(e && e.message ? e.message : e);
      }
      if (this._aborted) return;
      this.responseURL = this._url;
      this.readyState = 4;
      const n = body ? body.byteLength : 0;
      this._emit('progress', { lengthComputable: true, loaded: n, total: n });
      this._emit('readystatechange');
      this._emit(this.status < 400 ? 'load' : 'error');
      this._emit('loadend');
    })();
  }
}
globalThis.XMLHttpRequest ??= FileXMLHttpRequest;

function triangles(mesh) {
  const indices = mesh.getTotalIndices();
  return (indices > 0 ? indices : mesh.getTotalVertices()) / 3;
}

/// The Babylon node made for a mesh's glTF node: its parent when the glTF mesh has several
/// primitives ("<node>_primitive0"...), else the mesh itself.
function gltfNode(mesh) {
  return mesh.parent && /_primitive\d+$/.test(mesh.name) ? mesh.parent : mesh;
}

function geometryMeshes(scene) {
  return scene.meshes.filter((m) => m.getTotalVertices && m.getTotalVertices() > 0);
}

function enabled(scene) {
  const meshes = geometryMeshes(scene).filter((m) => m.isEnabled() && m.isVisible);
  return {
    enabled_meshes: [...new Set(meshes.map((m) => gltfNode(m).name))],
    enabled_triangles: meshes.reduce((s, m) => s + triangles(m), 0),
  };
}

/// Loads `source` (bytes or a URL) into a fresh scene; `gltfOptions` for the glTF plugin.
/// Returns what is enabled when it resolves and once complete, and the MSFT_lod events.
async function loadInto(source, gltfOptions, withBytesRead) {
  const engine = new NullEngine();
  const scene = new Scene(engine);
  let fileLoader = null;
  let msftLod = null;
  const snapshot = () => ({ ...enabled(scene), ...(withBytesRead ? { bytes_read: served.bytes } : {}) });
  // The plugin is activated before it parses; its onExtensionLoadedObservable then sees each
  // glTF extension's loader (the onExtensionLoaded plugin option is not taken by copyFrom).
  const activated = SceneLoader.OnPluginActivatedObservable.add((plugin) => {
    if (plugin.name !== 'gltf') return;
    fileLoader = plugin;
    plugin.onExtensionLoadedObservable.add((extension) => {
      if (extension.name !== 'MSFT_lod' || !extension.enabled) return;
      msftLod = { max_lods_to_load: extension.maxLODsToLoad, node_lods_loaded: [] };
      extension.onNodeLODsLoadedObservable.add((index) => {
        msftLod.node_lods_loaded.push({ index, ...snapshot() });
      });
    });
  });
  served.requests = 0;
  served.bytes = 0;
  try {
    const t0 = performance.now();
    await AppendSceneAsync(source, scene, { pluginExtension: '.glb', pluginOptions: { gltf: gltfOptions } });
    const t1 = performance.now();
    const ready = snapshot();
    if (fileLoader) await fileLoader.whenCompleteAsync();
    const t2 = performance.now();
    const withLods = scene.meshes.filter((m) => m.getLODLevels && m.getLODLevels().length > 0);
    const meshes = geometryMeshes(scene).map((m) => {
      const node = gltfNode(m);
      return {
        name: m.name,
        node: node.name,
        triangles: triangles(m),
        enabled: m.isEnabled() && m.isVisible,
        lod_levels: (m.getLODLevels ? m.getLODLevels() : []).map((l) => ({
          distance_or_coverage: l.distanceOrScreenCoverage,
          mesh: l.mesh ? l.mesh.name : null,
        })),
        extras: node.metadata && node.metadata.gltf ? node.metadata.gltf.extras ?? null : null,
      };
    });
    const now = enabled(scene);
    return {
      version: engine.constructor.Version ?? null,
      ready_ms: t1 - t0,
      complete_ms: t2 - t1,
      ready,
      msft_lod: msftLod,
      meshes,
      scene_triangles: now.enabled_triangles,
      scene_meshes: now.enabled_meshes,
      lod_switching: withLods.length > 0,
      screen_coverage: withLods.map((m) => ({ mesh: m.name, use_lod_screen_coverage: m.useLODScreenCoverage })),
      requests: served.requests,
      bytes_read: served.bytes,
    };
  } finally {
    SceneLoader.OnPluginActivatedObservable.remove(activated);
    scene.dispose();
    engine.dispose();
  }
}

async function load(file, maxLods) {
  const data = await readFile(file);
  const options = maxLods === null ? {} : { extensionOptions: { MSFT_lod: { maxLODsToLoad: maxLods } } };
  const whole = await loadInto(new Uint8Array(data.buffer, data.byteOffset, data.byteLength), options, false);
  const streamed = await loadInto(pathToFileURL(resolve(file)).href, { ...options, useRangeRequests: true }, true);
  const { version, requests, bytes_read, ...rest } = whole;
  return {
    file,
    bytes: data.byteLength,
    babylon: version,
    ...rest,
    streamed: {
      ready: streamed.ready,
      msft_lod: streamed.msft_lod,
      scene_triangles: streamed.scene_triangles,
      scene_meshes: streamed.scene_meshes,
      lod_switching: streamed.lod_switching,
      requests: streamed.requests,
      bytes_read: streamed.bytes_read,
    },
  };
}

const args = process.argv.slice(2);
let maxLods = null;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--max-lods') {
    maxLods = Number(args[++i]);
    if (!Number.isInteger(maxLods) || maxLods <= 0) {
      process.stderr.write('--max-lods needs a positive integer\n');
      process.exit(2);
    }
  } else {
    files.push(args[i]);
  }
}
if (files.length === 0) {
  process.stderr.write('usage: node tools/babylon-load/load.mjs [--max-lods N] FILE.glb...\n');
  process.exit(2);
}

// Babylon's Logger bound console.log/warn/error when it was imported (the engine's banner goes
// through Logger.Log): send its messages to stderr to keep stdout for the JSON lines, and collect
// warnings and errors per file.
let warnings = [];
Logger.Log = (message) => process.stderr.write(`${message}\n`);
Logger.Warn = (message) => warnings.push(String(message));
Logger.Error = (message) => warnings.push(String(message));

let code = 0;
for (const file of files) {
  warnings = [];
  let line;
  try {
    line = { ...(await load(file, maxLods)), warnings };
  } catch (e) {
    if (e && e.code && String(e.code).startsWith('E')) {
      line = { file, error: `cannot read: ${e.message}` };
      code = 2;
    } else {
      line = { file, error: String(e && e.message ? e.message : e), warnings };
      code = Math.max(code, 1);
    }
  }
  process.stdout.write(JSON.stringify(line) + '\n');
}
process.exit(code);
