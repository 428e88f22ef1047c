#!/usr/bin/env node
// Load GLB files with three.js's GLTFLoader under Node, the way a web page parses them.
//
// Usage: node tools/threejs-load/load.mjs FILE.glb...
//
// Prints one JSON line per file to stdout:
//   {"file", "bytes",
//    "parse_ms",        // loader.parse() until onLoad: the scene (the first MSFT_lod level)
//    "all_levels_ms",   // then every node (three.js ignores MSFT_lod: the coarser levels too)
//    "nodes": [{"name", "triangles", "position_array", "bbox_min", "bbox_max"}...],
//                       // "triangles": the node's own mesh, not its child nodes'

//    "triangles",       // sum over "nodes"
//    "scene_triangles", // triangles in gltf.scene: what three.js draws (MSFT_lod levels left out)
//    "scene_meshes",    // names of the meshes' nodes in gltf.scene
//    "scene_instanced_meshes", // InstancedMeshes in gltf.scene (EXT_mesh_gpu_instancing)
//    "scene_drawn_triangles",  // scene_triangles with each InstancedMesh's counted per instance
//    "warnings": [...]} // what GLTFLoader printed with console.warn (unknown extensions, ...)
// Bounding boxes are in the node's space after its transform (what is drawn), so a quantised
// file and its float twin must agree within the quantisation step. "position_array" is the
// typed array three.js keeps POSITION in (Float32Array, Int16Array...).
// A file that does not load gets {"file", "error"}.
//
// Exit code: 0 when every file loads, 1 when one does not, 2 on a usage or read error.
//
// Stubbed, because Node has no DOM: images are not decoded. A plugin's loadTexture hook gives
// every texture a blank THREE.Texture, so materials, samplers and KHR_texture_transform are still
// built on it; the PNG bytes are never looked at (nor timed). `self` is set to globalThis for
// code that expects a browser's global object.

import { readFile } from 'node:fs/promises';
import { performance } from 'node:perf_hooks';
import { Box3, Texture } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

globalThis.self ??= globalThis;

/// GLTFLoader plugin: a blank texture instead of decoding the image.
function stubTextures() {
  return {
    name: 'SYLVA_stub_textures',
    loadTexture: () => Promise.resolve(new Texture()),
  };
}

function parse(loader, arrayBuffer) {
  return new Promise((resolve, reject) => loader.parse(arrayBuffer, '', resolve, reject));
}

/// Triangles drawn: each InstancedMesh's triangles times its instances.
function drawnTriangles(object) {
  let n = 0;
  object.traverse((o) => {
    if (o.isMesh) {
      const geometry = o.geometry;
      const own = (geometry.index ? geometry.index.count : geometry.attributes.position.count) / 3;
      n += own * (o.isInstancedMesh ? o.count : 1);
    }
  });
  return n;
}

function triangles(object) {
  let n = 0;
  object.traverse((o) => {
    if (o.isMesh) {
      const geometry = o.geometry;
      n += (geometry.index ? geometry.index.count : geometry.attributes.position.count) / 3;
    }
  });
  return n;
}

/// Triangles of `object`'s own glTF node (its primitives), leaving out child glTF nodes.
function ownTriangles(object, associations, index) {
  let n = 0;
  const visit = (o) => {
    const a = associations.get(o);
    if (o !== object && a && a.nodes !== undefined && a.nodes !== index) return;
    if (o.isMesh) {
      const geometry = o.geometry;
      n += (geometry.index ? geometry.index.count : geometry.attributes.position.count) / 3;
    }
    o.children.forEach(visit);
  };
  visit(object);
  return n;
}

function positionArray(object) {
  let name = null;
  object.traverse((o) => {
    if (o.isMesh && name === null) {
      const position = o.geometry.attributes.position;
      name = (position.isInterleavedBufferAttribute ? position.data.array : position.array).constructor.name;
    }
  });
  return name;
}

async function load(file) {
  const data = await readFile(file);
  const arrayBuffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
  const warnings = [];
  const warn = console.warn;
  console.warn = (...args) => warnings.push(args.map(String).join(' '));
  try {
    const loader = new GLTFLoader().register(stubTextures);
    const t0 = performance.now();
    const gltf = await parse(loader, arrayBuffer);
    const t1 = performance.now();
    const sceneTriangles = triangles(gltf.scene);
    const sceneMeshes = [];
    let instancedMeshes = 0;
    gltf.scene.traverse((o) => {
      if (o.isMesh) sceneMeshes.push(o.parent && o.parent.name && !o.name ? o.parent.name : o.name);
      if (o.isInstancedMesh) instancedMeshes += 1;
    });
    const sceneDrawnTriangles = drawnTriangles(gltf.scene);
    const nodes = await gltf.parser.getDependencies('node');
    const t2 = performance.now();
    const report = nodes.map((node, index) => {
      // A node of the scene carries its parents' transforms too (identity here); the others
      // have none.
      node.updateWorldMatrix(true, true);
      const box = new Box3().setFromObject(node);
      return {
        name: node.name,
        triangles: ownTriangles(node, gltf.parser.associations, index),
        position_array: positionArray(node),
        bbox_min: box.isEmpty() ? null : box.min.toArray(),
        bbox_max: box.isEmpty() ? null : box.max.toArray(),
      };
    });
    return {
      file,
      bytes: data.byteLength,
      parse_ms: t1 - t0,
      all_levels_ms: t2 - t1,
      nodes: report,
      triangles: report.reduce((sum, n) => sum + n.triangles, 0),
      scene_triangles: sceneTriangles,
      scene_meshes: sceneMeshes,
      scene_instanced_meshes: instancedMeshes,
      scene_drawn_triangles: sceneDrawnTriangles,
      warnings,
    };
  } finally {
    console.warn = warn;
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  process.stderr.write('usage: node tools/threejs-load/load.mjs FILE.glb...\n');
  process.exit(2);
}
let code = 0;
for (const file of files) {
  try {
    process.stdout.write(JSON.stringify(await load(file)) + '\n');
  } catch (e) {
    if (e && e.code && String(e.code).startsWith('E')) {
      process.stdout.write(JSON.stringify({ file, error: `cannot read: ${e.message}` }) + '\n');
      code = 2;
    } else {
      process.stdout.write(JSON.stringify({ file, error: String(e && e.message ? e.message : e) }) + '\n');
      code = Math.max(code, 1);
    }
  }
}
process.exit(code);
