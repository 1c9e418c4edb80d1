#include "stablebc/onnx/onnx_export.h"

#include <fmt/format.h>
#include <onnx/checker.h>
#include <onnx/onnx_pb.h>
#include <onnx/shape_inference/implementation.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "stablebc/common/atomic_file.h"
#include "stablebc/common/error.h"
#include "stablebc/models/runtime_export.h"

namespace stablebc::models {
namespace {

constexpr const char* kInput = "state";
constexpr const char* kOutput = "action";
constexpr const char* kBatch = "batch";

// Builds the graph node by node; every intermediate value gets a fresh name.
class GraphBuilder {
 public:
  explicit GraphBuilder(onnx::GraphProto* g) : g_(g) {}

  std::string constant(const std::string& name, const std::vector<float>& v, std::vector<int64_t> dims) {
    auto* t = g_->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) t->add_dims(d);
    std::string raw(v.size() * sizeof(float), '\0');  // little-endian, as ONNX's raw_data is
    std::memcpy(raw.data(), v.data(), raw.size());
    t->set_raw_data(raw);
    return name;
  }
  std::string ints(const std::string& name, const std::vector<int64_t>& v) {
    auto* t = g_->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::INT64);
    t->add_dims(static_cast<int64_t>(v.size()));
    for (int64_t x : v) t->add_int64_data(x);
    return name;
  }
  std::string node(const std::string& op, const std::vector<std::string>& inputs, const std::string& hint,
                   const std::string& output = "") {
    auto* n = g_->add_node();
    n->set_op_type(op);
    n->set_name(fmt::format("{}_{}", hint, g_->node_size()));
    for (const auto& i : inputs) n->add_input(i);
    const std::string out = output.empty() ? fmt::format("{}_{}", hint, g_->node_size()) : output;
    n->add_output(out);
    last_ = n;
    return out;
  }
  void attribute(const std::string& name, int64_t value) {
    auto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(value);
  }
  // y = x W^T + b (W stored [out, in], as the runtime's and torch's Linear).
  std::string dense(const std::string& x, const runtime::PolicyWeights::Layer& l, const std::string& prefix,
                    size_t i, const std::string& output = "") {
    const auto w = constant(fmt::format("{}{}.weight", prefix, i), l.weight, {l.out, l.in});
    const auto b = constant(fmt::format("{}{}.bias", prefix, i), l.bias, {l.out});
    const auto y = node("Gemm", {x, w, b}, fmt::format("{}{}", prefix, i), output);
    attribute("transB", 1);
    return y;
  }

 private:
  onnx::GraphProto* g_;
  onnx::NodeProto* last_ = nullptr;
};

void value_info(onnx::ValueInfoProto* v, const std::string& name, int64_t columns) {
  v->set_name(name);
  auto* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  t->mutable_shape()->add_dim()->set_dim_param(kBatch);
  t->mutable_shape()->add_dim()->set_dim_value(columns);
}

void check(onnx::ModelProto& model, const std::string& what) {
  try {
    onnx::checker::check_model(model);
    // Strict: a node whose shapes do not fit is an error, not a warning.
    onnx::shape_inference::InferShapes(model, onnx::OpSchemaRegistry::Instance(),
                                       onnx::ShapeInferenceOptions(true, 1, false));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: ONNX's checker refuses the model: {}", what, e.what()));
  }
}

}  // namespace

std::string onnx_model(const runtime::PolicyWeights& w, const std::string& dynamics) {
  onnx::ModelProto model;
  model.set_ir_version(onnx::IR_VERSION);
  model.set_producer_name("stablebc");
  model.set_producer_version(STABLEBC_VERSION);
  model.set_doc_string(fmt::format("{} policy of task {} (nx {}, ny {}, nu {}): action = policy(state), "
                                   "state = (x, y), unclipped",
                                   w.algorithm, w.task, w.nx, w.ny, w.nu));
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"task", w.task},
                                                        {"algorithm", w.algorithm},
                                                        {"dynamics", dynamics},
                                                        {"nx", std::to_string(w.nx)},
                                                        {"ny", std::to_string(w.ny)},
                                                        {"nu", std::to_string(w.nu)}}) {
    auto* p = model.add_metadata_props();
    p->set_key(key);
    p->set_value(value);
  }
  auto* g = model.mutable_graph();
  g->set_name("stablebc_policy");
  value_info(g->add_input(), kInput, w.nx + w.ny);
  value_info(g->add_output(), kOutput, w.nu);
  GraphBuilder b(g);

  std::string in = kInput;
  if (!w.encoder.empty()) {
    // (x, pixels) -> (x, E(pixels / pixel_scale)), as the exported module does.
    const auto axes = b.ints("columns", {1});
    const auto x = b.node("Slice", {kInput, b.ints("x.start", {0}), b.ints("x.end", {w.nx}), axes}, "x");
    const auto pixels =
        b.node("Slice", {kInput, b.ints("y.start", {w.nx}), b.ints("y.end", {w.nx + w.ny}), axes}, "pixels");
    std::string h = b.node("Div", {pixels, b.constant("pixel_scale", {w.pixel_scale}, {})}, "scaled");
    for (size_t i = 0; i < w.encoder.size(); ++i) {
      h = b.dense(h, w.encoder[i], "encoder", i);
      if (i + 1 < w.encoder.size()) h = b.node("Relu", {h}, "encoder_relu");
    }
    in = b.node("Concat", {x, h}, "x_code");
    b.attribute("axis", 1);
  }
  const auto n = static_cast<int64_t>(w.input_mean.size());
  std::string h = b.node("Div",
                         {b.node("Sub", {in, b.constant("input_mean", w.input_mean, {n})}, "centred"),
                          b.constant("input_std", w.input_std, {n})},
                         "normalised");
  const bool tanh = w.activation == runtime::Activation::kTanh;
  for (size_t i = 0; i < w.layers.size(); ++i) {
    h = b.dense(h, w.layers[i], "layer", i);
    if (i + 1 < w.layers.size()) h = b.node(tanh ? "Tanh" : "Relu", {h}, tanh ? "tanh" : "relu");
  }
  const auto scaled = b.node("Mul", {h, b.constant("output_scale", w.output_scale, {w.nu})}, "output_scaled");
  b.node("Add", {scaled, b.constant("output_offset", w.output_offset, {w.nu})}, "output", kOutput);

  check(model, fmt::format("the {} policy of task {}", w.algorithm, w.task));
  std::string bytes;
  if (!model.SerializeToString(&bytes)) throw InputError("the ONNX model could not be serialized");
  return bytes;
}

void export_onnx(const ExportedPolicy& policy, const std::string& path) {
  const auto bytes = onnx_model(runtime_weights(policy), policy.info().dynamics);
  write_bytes_atomically(path, bytes);
}

OnnxModelInfo read_onnx_info(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": ONNX file not found or not readable");
  std::stringstream bytes;
  bytes << f.rdbuf();
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes.str())) throw InputError(path + ": not an ONNX model (protobuf parse failed)");
  check(model, path);
  OnnxModelInfo info;
  info.ir_version = model.ir_version();
  for (const auto& o : model.opset_import())
    if (o.domain().empty()) info.opset = o.version();
  const auto& g = model.graph();
  if (g.input_size() != 1 || g.output_size() != 1)
    throw InputError(fmt::format("{}: {} inputs and {} outputs; a stablebc policy has one of each", path,
                                 g.input_size(), g.output_size()));
  auto columns = [&](const onnx::ValueInfoProto& v, std::string* batch) -> int64_t {
    const auto& shape = v.type().tensor_type().shape();
    if (shape.dim_size() != 2 || !shape.dim(1).has_dim_value())
      throw InputError(fmt::format("{}: {} is not a [batch, n] tensor", path, v.name()));
    if (batch) *batch = shape.dim(0).dim_param();
    return shape.dim(1).dim_value();
  };
  info.input = g.input(0).name();
  info.output = g.output(0).name();
  info.state_size = columns(g.input(0), &info.batch_dimension);
  info.nu = columns(g.output(0), nullptr);
  info.nodes = g.node_size();
  info.initializers = g.initializer_size();
  for (const auto& p : model.metadata_props()) info.metadata.emplace_back(p.key(), p.value());
  return info;
}

}  // namespace stablebc::models
