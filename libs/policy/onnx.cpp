#include "policy/onnx.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/binary_io.h"
#include "core/format.h"

namespace rdip::policy {

namespace {

constexpr int kOpset = 13;

void add_tensor(onnx::GraphProto& g, const std::string& name, std::vector<std::int64_t> dims, const float* data,
                std::size_t n) {
  onnx::TensorProto* t = g.add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  for (auto d : dims) t->add_dims(d);
  t->set_raw_data(std::string(reinterpret_cast<const char*>(data), n * sizeof(float)));
}

void set_io(onnx::ValueInfoProto* v, const std::string& name, std::int64_t features) {
  v->set_name(name);
  auto* tt = v->mutable_type()->mutable_tensor_type();
  tt->set_elem_type(onnx::TensorProto::FLOAT);
  tt->mutable_shape()->add_dim()->set_dim_param("batch");
  tt->mutable_shape()->add_dim()->set_dim_value(features);
}

std::vector<float> floats(const onnx::TensorProto& t) {
  if (t.has_raw_data()) {
    std::vector<float> v(t.raw_data().size() / sizeof(float));
    std::memcpy(v.data(), t.raw_data().data(), v.size() * sizeof(float));
    return v;
  }
  return {t.float_data().begin(), t.float_data().end()};
}

}  // namespace

Status export_onnx(const Policy& policy, const std::string& path) {
  const auto& mlp = policy.mlp();
  onnx::ModelProto m;
  m.set_ir_version(onnx::IR_VERSION);
  m.set_producer_name("rdip");
  m.set_model_version(1);
  m.set_doc_string("RDIP deterministic policy: action = tanh(mlp(obs)) in [-1, 1]; u = u_max * action [rad/s^2]");
  auto* op = m.add_opset_import();
  op->set_domain("");
  op->set_version(kOpset);
  const auto& info = policy.info();
  auto meta = [&](const std::string& k, const std::string& v) {
    auto* p = m.add_metadata_props();
    p->set_key(k);
    p->set_value(v);
  };
  meta("ep_encoding", info.ep_encoding == EpEncoding::kOneHot ? "onehot" : "scalar");
  meta("rate_scale", format_number(info.rate_scale, 9));
  meta("u_max", format_number(info.u_max, 9));
  meta("notes", info.notes);
  meta("observation", "Eq. (13): sin/cos of theta, alpha, beta; rates * rate_scale; target EP (docs/policy_format.md)");

  onnx::GraphProto* g = m.mutable_graph();
  g->set_name("rdip_policy");
  set_io(g->add_input(), "obs", policy.obs_size());
  set_io(g->add_output(), "action", policy.act_size());
  std::string x = "obs";
  for (nn::Index l = 0; l < mlp.num_layers(); ++l) {
    const auto& layer = mlp.layer(l);
    const auto W = layer.weight();  // out x in
    const auto b = layer.bias();
    const auto out = W.rows(), in = W.cols();
    std::vector<float> w(static_cast<std::size_t>(out * in));
    for (nn::Index o = 0; o < out; ++o)
      for (nn::Index i = 0; i < in; ++i) w[static_cast<std::size_t>(o * in + i)] = W(o, i);  // row-major [out, in]
    const std::string L = std::to_string(l);
    add_tensor(*g, "W" + L, {out, in}, w.data(), w.size());
    add_tensor(*g, "b" + L, {out}, b.data(), static_cast<std::size_t>(out));
    onnx::NodeProto* n = g->add_node();
    n->set_op_type("Gemm");
    n->set_name("gemm" + L);
    n->add_input(x), n->add_input("W" + L), n->add_input("b" + L);
    const std::string y = "z" + L;
    n->add_output(y);
    auto* tb = n->add_attribute();
    tb->set_name("transB");
    tb->set_type(onnx::AttributeProto::INT);
    tb->set_i(1);
    x = y;
    const bool last = l + 1 == mlp.num_layers();
    onnx::NodeProto* a = g->add_node();
    a->set_op_type(last ? "Tanh" : "Relu");
    a->set_name((last ? "tanh" : "relu") + L);
    a->add_input(x);
    x = last ? "action" : "h" + L;
    a->add_output(x);
  }
  std::string bytes;
  if (!m.SerializeToString(&bytes)) return Error{"cannot serialise the ONNX model for " + path};
  return write_file_atomically(path, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
}

Result<OnnxPolicy> OnnxPolicy::load(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  onnx::ModelProto m;
  if (!m.ParseFromArray(bytes->data(), static_cast<int>(bytes->size())))
    return Error{path + ": not an ONNX model (protobuf parse failed)"};
  try {
    onnx::checker::check_model(m);
  } catch (const std::exception& e) {
    return Error{path + ": rejected by onnx::checker: " + e.what()};
  }
  OnnxPolicy p;
  for (const auto& o : m.opset_import())
    if (o.domain().empty() || o.domain() == "ai.onnx") p.opset_ = static_cast<int>(o.version());
  for (const auto& kv : m.metadata_props()) p.metadata_[kv.key()] = kv.value();
  const auto& g = m.graph();
  if (g.input_size() != 1 || g.output_size() != 1)
    return Error{path + ": expected one input and one output, got " + std::to_string(g.input_size()) + " and " +
                 std::to_string(g.output_size())};
  std::map<std::string, const onnx::TensorProto*> init;
  for (const auto& t : g.initializer()) init[t.name()] = &t;
  std::string x = g.input(0).name();
  int width = -1;
  for (const auto& n : g.node()) {
    if (n.input_size() < 1 || n.input(0) != x || n.output_size() != 1)
      return Error{path + ": node '" + n.name() + "' is not a chain step from '" + x + "'"};
    Node node;
    if (n.op_type() == "Gemm") {
      node.op = Node::Op::kGemm;
      for (const auto& a : n.attribute()) {
        const bool ok = (a.name() == "transB" && a.i() == 1) || (a.name() == "transA" && a.i() == 0) ||
                        ((a.name() == "alpha" || a.name() == "beta") && a.f() == 1.0f);
        if (!ok) return Error{path + ": Gemm '" + n.name() + "': unsupported attribute " + a.name()};
      }
      if (n.input_size() != 3 || !init.count(n.input(1)) || !init.count(n.input(2)))
        return Error{path + ": Gemm '" + n.name() + "' needs a weight and a bias initializer"};
      const auto& W = *init[n.input(1)];
      const auto& b = *init[n.input(2)];
      if (W.dims_size() != 2 || b.dims_size() != 1 || b.dims(0) != W.dims(0))
        return Error{path + ": Gemm '" + n.name() + "': weight/bias shapes do not match"};
      node.out = static_cast<int>(W.dims(0)), node.in = static_cast<int>(W.dims(1));
      node.w = floats(W), node.b = floats(b);
      if (node.w.size() != static_cast<std::size_t>(node.out) * node.in || node.b.size() != static_cast<std::size_t>(node.out))
        return Error{path + ": Gemm '" + n.name() + "': initializer sizes do not match their dims"};
      if (width < 0) p.obs_size_ = node.in;
      else if (width != node.in)
        return Error{path + ": Gemm '" + n.name() + "' takes " + std::to_string(node.in) + " inputs, gets " + std::to_string(width)};
      width = node.out;
    } else if (n.op_type() == "Relu") {
      node.op = Node::Op::kRelu;
    } else if (n.op_type() == "Tanh") {
      node.op = Node::Op::kTanh;
    } else {
      return Error{path + ": unsupported operator " + n.op_type() + " (the exporter writes Gemm, Relu, Tanh)"};
    }
    x = n.output(0);
    p.nodes_.push_back(std::move(node));
  }
  if (x != g.output(0).name()) return Error{path + ": the chain does not end at the output '" + g.output(0).name() + "'"};
  if (width < 1) return Error{path + ": no Gemm node"};
  p.act_size_ = width;
  return p;
}

void OnnxPolicy::act(const float* obs, int n, float* actions) const {
  std::vector<float> cur, next;
  for (int k = 0; k < n; ++k) {
    cur.assign(obs + static_cast<std::ptrdiff_t>(k) * obs_size_, obs + static_cast<std::ptrdiff_t>(k + 1) * obs_size_);
    for (const Node& node : nodes_) {
      switch (node.op) {
        case Node::Op::kGemm:
          next.assign(static_cast<std::size_t>(node.out), 0.0f);
          for (int o = 0; o < node.out; ++o) {
            float s = node.b[static_cast<std::size_t>(o)];
            for (int i = 0; i < node.in; ++i) s += node.w[static_cast<std::size_t>(o) * node.in + i] * cur[static_cast<std::size_t>(i)];
            next[static_cast<std::size_t>(o)] = s;
          }
          cur.swap(next);
          break;
        case Node::Op::kRelu:
          for (float& v : cur) v = v > 0 ? v : 0.0f;
          break;
        case Node::Op::kTanh:
          for (float& v : cur) v = std::tanh(v);
          break;
      }
    }
    std::copy(cur.begin(), cur.end(), actions + static_cast<std::ptrdiff_t>(k) * act_size_);
  }
}

}  // namespace rdip::policy
