#!/usr/bin/env node
// Validate glTF 2.0 assets (.glb / .gltf) with the Khronos glTF-Validator.
//
// Usage: node tools/gltf-validate/validate.mjs FILE...
//
// Prints one JSON line per file to stdout:
//   {"file":..., "errors":N, "warnings":N, "infos":N, "hints":N,
//    "messages":[{code,message,pointer,severity}...],   // errors + warnings only
//    "info_codes":[...]}                                // distinct info codes
// A file that could not be read or not be recognised as glTF/GLB at all gets
//   {"file":..., "fatal":"..."}
//
// Exit code: 0 if every file has zero errors and zero warnings,
//            1 if any file has an error or a warning,
//            2 on a usage error or an I/O / fatal error (takes precedence).
//
// Severities (validator numbering): 0 = error, 1 = warning, 2 = info, 3 = hint.
// ACCESSOR_INDEX_TRIANGLE_DEGENERATE is promoted to an error.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import * as validator from 'gltf-validator';

const SEVERITY_OVERRIDES = {
  ACCESSOR_INDEX_TRIANGLE_DEGENERATE: 0,
};

function usage(stream) {
  stream.write(
    'usage: node tools/gltf-validate/validate.mjs FILE...\n' +
      '  FILE: .glb or .gltf (external uris of a .gltf resolve relative to it)\n' +
      `  validator: gltf-validator ${validator.version()}\n`,
  );
}

function formatFor(file) {
  const ext = path.extname(file).toLowerCase();
  if (ext === '.glb') return 'glb';
  if (ext === '.gltf') return 'gltf';
  return undefined; // let the validator auto-detect from the first byte
}

function externalResourceFunctionFor(file) {
  const dir = path.dirname(path.resolve(file));
  return async (uri) => {
    const target = path.resolve(dir, decodeURIComponent(uri));
    const data = await readFile(target);
    return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  };
}

function summarize(file, report) {
  const issues = report.issues ?? {};
  const all = issues.messages ?? [];
  const messages = [];
  const infoCodes = new Set();
  for (const m of all) {
    if (m.severity === 0 || m.severity === 1) {
      const out = {
        code: m.code,
        message: m.message,
        pointer: m.pointer ?? null,
        severity: m.severity,
      };
      // GLB-level issues have a byte offset instead of a JSON pointer.
      if (m.offset !== undefined) out.offset = m.offset;
      messages.push(out);
    } else if (m.severity === 2) {
      infoCodes.add(m.code);
    }
  }
  return {
    file,
    errors: issues.numErrors ?? 0,
    warnings: issues.numWarnings ?? 0,
    infos: issues.numInfos ?? 0,
    hints: issues.numHints ?? 0,
    messages,
    info_codes: [...infoCodes].sort(),
  };
}

async function validateFile(file) {
  let bytes;
  try {
    const data = await readFile(file);
    bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  } catch (err) {
    return { line: { file, fatal: `cannot read file: ${err.message}` }, status: 2 };
  }
  let report;
  try {
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      format: formatFor(file),
      maxIssues: 0,
      writeTimestamp: false,
      severityOverrides: SEVERITY_OVERRIDES,
      externalResourceFunction: externalResourceFunctionFor(file),
    });
  } catch (err) {
    // Rejection: invalid arguments or the format could not be detected.
    return { line: { file, fatal: `validator rejected input: ${String(err)}` }, status: 2 };
  }
  const line = summarize(file, report);
  return { line, status: line.errors > 0 || line.warnings > 0 ? 1 : 0 };
}

async function main(argv) {
  let files = argv;
  if (files[0] === '--') files = files.slice(1);
  else if (files.some((a) => a === '-h' || a === '--help')) {
    usage(process.stdout);
    return 0;
  }
  if (files.length === 0) {
    usage(process.stderr);
    return 2;
  }
  let status = 0;
  for (const file of files) {
    const { line, status: s } = await validateFile(file);
    process.stdout.write(JSON.stringify(line) + '\n');
    if (line.fatal) process.stderr.write(`${file}: ${line.fatal}\n`);
    status = Math.max(status, s);
  }
  return status;
}

main(process.argv.slice(2)).then(
  (code) => {
    process.exitCode = code;
  },
  (err) => {
    process.stderr.write(`gltf-validate: ${err?.stack ?? err}\n`);
    process.exitCode = 2;
  },
);
