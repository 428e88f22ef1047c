// EZ-Tree's Tree.generate() timed in Node, for scripts/eztree-compare.sh.
//
// Usage: node eztree-bench.mjs [--runs N] [--warmup W] [--presets "Ash Small,Oak Large"]
// ES modules resolve bare imports from the script's own folder, so the compare script copies this
// file into the scratch folder where @dgreenheck/ez-tree and three are installed and runs it
// there. Prints one JSON object on stdout.
//
// Node has no DOM: ez-tree loads its bark and leaf textures through three's TextureLoader when the
// module is first imported, which creates <img> elements. A stub `document` gives it inert images
// (the textures never load; generate() only attaches them to materials), so the timing covers the
// geometry and three's BufferGeometry/material objects, as in a browser, without image decoding.
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';

function parseArgs(argv) {
  const out = { runs: 15, warmup: 5, presets: null };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const next = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--runs') out.runs = parseInt(next(), 10);
    else if (a === '--warmup') out.warmup = parseInt(next(), 10);
    else if (a === '--presets') out.presets = next().split(',').map((s) => s.trim()).filter(Boolean);
    else throw new Error(`unknown argument ${a}`);
  }
  if (!(out.runs >= 1) || !(out.warmup >= 0)) throw new Error('--runs must be ≥ 1 and --warmup ≥ 0');
  return out;
}

const stubElement = () => ({
  style: {},
  addEventListener() {},
  removeEventListener() {},
  setAttribute() {},
  getContext() { return null; },
  set src(_v) {},
  get src() { return ''; },
});
globalThis.document = {
  createElementNS: () => stubElement(),
  createElement: () => stubElement(),
};

const args = parseArgs(process.argv.slice(2));
const { Tree, TreePreset } = await import('@dgreenheck/ez-tree');
// The packages' `exports` hide package.json from import/require: read it beside this script.
const versionOf = (pkg) => {
  try {
    return JSON.parse(readFileSync(new URL(`./node_modules/${pkg}/package.json`, import.meta.url))).version;
  } catch {
    return null;
  }
};
const THREE = await import('three');

const names = args.presets ?? Object.keys(TreePreset);
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};

for (const name of names) {
  if (!(name in TreePreset)) {
    throw new Error(`no EZ-Tree preset "${name}" (have: ${Object.keys(TreePreset).join(', ')})`);
  }
}
const trees = names.map((name) => {
  const tree = new Tree();
  tree.options.copy(structuredClone(TreePreset[name]));
  return tree;
});
// Warm-up rounds over every preset first (the JIT warms on all of them), then the timed rounds,
// round-robin so that a slow spell of the machine is spread over all presets.
const ms = names.map(() => []);
for (let round = 0; round < args.warmup + args.runs; round++) {
  trees.forEach((tree, i) => {
    const t0 = performance.now();
    tree.generate();
    const t1 = performance.now();
    if (round >= args.warmup) ms[i].push(t1 - t0);
  });
}

const tris = (mesh) => (mesh.geometry.index ? mesh.geometry.index.count / 3 : 0);
const verts = (mesh) => mesh.geometry.getAttribute('position')?.count ?? 0;
const trellisTriangles = (tree) => {
  let n = 0;
  tree.trellisMesh?.traverse((o) => {
    if (o.isMesh) n += tris(o);
  });
  return n;
};
const results = names.map((name, i) => {
  const tree = trees[i];
  const branchTriangles = tris(tree.branchesMesh);
  const leafTriangles = tris(tree.leavesMesh);
  const triangles = branchTriangles + leafTriangles;
  const medianMs = median(ms[i]);
  return {
    preset: name,
    branch_triangles: branchTriangles,
    leaf_triangles: leafTriangles,
    triangles,
    branch_vertices: verts(tree.branchesMesh),
    leaf_vertices: verts(tree.leavesMesh),
    // generate() stores indices as Uint16Array: past 65,536 vertices in one mesh they would wrap.
    uint16_index_overflow: verts(tree.branchesMesh) > 65536 || verts(tree.leavesMesh) > 65536,
    // The trellis (a support grid, only in the Trellis preset) is not part of the tree: not counted.
    trellis_triangles: trellisTriangles(tree),
    runs: ms[i].length,
    generate_ms_median: medianMs,
    generate_ms_min: Math.min(...ms[i]),
    generate_ms_max: Math.max(...ms[i]),
    triangles_per_sec: triangles / (medianMs / 1000),
    best_triangles_per_sec: triangles / (Math.min(...ms[i]) / 1000),
  };
});

process.stdout.write(JSON.stringify({
  ez_tree_version: versionOf('@dgreenheck/ez-tree'),
  three_version: versionOf('three') ?? THREE.REVISION,
  node_version: process.version,
  warmup: args.warmup,
  runs: args.runs,
  presets: results,
}) + '\n');
