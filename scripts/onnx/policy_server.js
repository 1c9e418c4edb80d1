'use strict';
// ONNX Runtime serving a stablebc ONNX policy to the toolkit
// (models/onnx/onnx_runtime.h: `eval --runtime onnx` and the ONNX parity test).
//
//   node policy_server.js MODEL.onnx STATE_SIZE
//
// stdin and stdout are one socket. First line out: JSON with the runtime's
// version and the model's input/output names and widths (found by running one
// row of zeros). Then each request [u32 rows, u32 columns, f32 rows*columns]
// gets [u32 rows, u32 nu, f32 rows*nu], little-endian. Errors: one line on
// stderr, exit status 1. One thread, all graph optimisations.
const ort = require('onnxruntime-node');
const version = require('onnxruntime-node/package.json').version;

function die(message) {
  process.stderr.write(String(message).split('\n')[0] + '\n');
  process.exit(1);
}

async function main() {
  const [model, columnsText] = process.argv.slice(2);
  const columns = Number(columnsText);
  if (!model || !Number.isInteger(columns) || columns < 1) die('usage: policy_server.js MODEL.onnx STATE_SIZE');
  let session;
  try {
    session = await ort.InferenceSession.create(model, {
      intraOpNumThreads: 1,
      interOpNumThreads: 1,
      executionMode: 'sequential',
      graphOptimizationLevel: 'all',
    });
  } catch (e) {
    die(`cannot load ${model}: ${e.message}`);
  }
  const input = session.inputNames[0];
  const output = session.outputNames[0];
  const run = async (rows, values) => {
    const out = await session.run({ [input]: new ort.Tensor('float32', values, [rows, columns]) });
    return out[output];
  };
  let nu;
  try {
    nu = (await run(1, new Float32Array(columns))).dims[1];
  } catch (e) {
    die(`a state of ${columns} values: ${e.message}`);
  }
  const hello = { onnxruntime: version, input, output, state_size: columns, nu };
  process.stdout.write(JSON.stringify(hello) + '\n');

  let pending = Buffer.alloc(0);
  let busy = false;
  const serve = async () => {
    if (busy) return;
    busy = true;
    while (pending.length >= 8) {
      const rows = pending.readUInt32LE(0);
      const cols = pending.readUInt32LE(4);
      if (cols !== columns) die(`a request of ${cols} columns; the model takes ${columns}`);
      const bytes = 8 + 4 * rows * cols;
      if (pending.length < bytes) break;
      // A copy: the socket's buffer need not be 4-byte aligned.
      const values = new Float32Array(rows * cols);
      Buffer.from(values.buffer).set(pending.subarray(8, bytes));
      pending = pending.subarray(bytes);
      let result;
      try {
        result = await run(rows, values);
      } catch (e) {
        die(`a batch of ${rows}: ${e.message}`);
      }
      const header = Buffer.alloc(8);
      header.writeUInt32LE(rows, 0);
      header.writeUInt32LE(nu, 4);
      const data = result.data;
      process.stdout.write(Buffer.concat([header, Buffer.from(data.buffer, data.byteOffset, data.byteLength)]));
    }
    busy = false;
  };
  process.stdin.on('data', (chunk) => {
    pending = Buffer.concat([pending, chunk]);
    serve();
  });
  process.stdin.on('end', () => process.exit(0));
}

main().catch((e) => die(e.stack || e));
