'use strict';
// ONNX Runtime's latency at batch 1 as node calls it (the InferenceSession's
// run, one thread, all graph optimisations), for scripts/bench_deadlines.sh:
//
//   node latency.js MODEL.onnx STATE_SIZE [CALLS]
//
// prints one JSON object: p50_us, p99_us, p999_us, max_us of CALLS timed calls
// after 1,000 untimed ones. The figure includes onnxruntime-node's N-API
// binding and the promise each run returns, which a C++ caller of ONNX
// Runtime would not pay; it is an upper bound on ONNX Runtime's own time.
const ort = require('onnxruntime-node');
const version = require('onnxruntime-node/package.json').version;

async function main() {
  const [model, columnsText, callsText] = process.argv.slice(2);
  const columns = Number(columnsText);
  const calls = Number(callsText || 100000);
  if (!model || !Number.isInteger(columns) || columns < 1 || !Number.isInteger(calls) || calls < 1) {
    process.stderr.write('usage: latency.js MODEL.onnx STATE_SIZE [CALLS]\n');
    process.exit(2);
  }
  const session = await ort.InferenceSession.create(model, {
    intraOpNumThreads: 1,
    interOpNumThreads: 1,
    executionMode: 'sequential',
    graphOptimizationLevel: 'all',
  });
  const input = session.inputNames[0];
  const state = new Float32Array(columns);
  for (let i = 0; i < columns; ++i) state[i] = 0.25 * (i + 1) - 1;
  const feeds = { [input]: new ort.Tensor('float32', state, [1, columns]) };
  for (let k = 0; k < 1000; ++k) await session.run(feeds);
  const us = new Float64Array(calls);
  for (let k = 0; k < calls; ++k) {
    const t0 = process.hrtime.bigint();
    await session.run(feeds);
    us[k] = Number(process.hrtime.bigint() - t0) / 1000;
  }
  us.sort();
  const at = (q) => us[Math.min(calls - 1, Math.floor(q * calls))];
  const result = { onnxruntime: version, calls, p50_us: at(0.5), p99_us: at(0.99), p999_us: at(0.999), max_us: us[calls - 1] };
  process.stdout.write(JSON.stringify(result) + '\n');
}

main().catch((e) => {
  process.stderr.write(`latency.js: ${String(e.message || e).split('\n')[0]}\n`);
  process.exit(1);
});
