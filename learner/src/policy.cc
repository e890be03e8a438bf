#include "whirl/learner/policy.h"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <immintrin.h>
#include <torch/torch.h>

#include "whirl/common/file_io.h"

namespace whirl::learner {
namespace {

using RowMajorMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One intra-op thread: torch's parallel reductions split work by thread count, so the bits of a
// result depend on it. Global to the process (torch has no per-call setting).
void UseOneThread() {
  if (at::get_num_threads() != 1) at::set_num_threads(1);
}

// Keeps the fit's buffers in the heap. A CVAE step allocates and frees tensors of a few MB (the
// first layer's 3,072 x 128 weights, their gradients, Adam's moments); above glibc's mmap
// threshold each one is mmap'ed and unmapped again, and the pages fault in anew at every step.
// glibc raises that threshold by itself only after some frees, so a fit took 0.34 s or 2.9 s
// (10 rows, 200 epochs), and 1.9 s or 12 s on 100 rows, from one run to the next
// (bench/bench_fit_scaling). Process-wide, set once before the first fit; results are unchanged.
void KeepBuffersInTheHeap() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    return true;
  }();
  (void)done;
}

// torch's CPU generator (mt19937) keeps only the low 32 bits of a seed; fold all 64 bits in
// (SplitMix64's finaliser) so that seeds differing in their high bits give different streams.
at::Generator MakeGenerator(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return at::detail::createCPUGenerator((z >> 32) ^ (z & 0xffffffffULL));
}

// a · bᵀ for a [m, k] and b [n, k]. With oneDNN (which libtorch is built with) rather than the
// BLAS it calls for torch::mm: the generic ATLAS build here is several times slower on the
// policies' wide first layers (3072-d conditions).
torch::Tensor ProductWithTransposed(const torch::Tensor& a, const torch::Tensor& b) {
  if (!at::hasMKLDNN()) return torch::mm(a, b.t());
  return torch::mkldnn_linear(a.is_mkldnn() ? a : a.contiguous().to_mkldnn(), b.contiguous(), c10::nullopt)
      .to_dense();
}

// A first layer's data input (it needs no gradient) in the forms its products take; built once per
// Fit when every step sees all the rows.
struct WideInput {
  torch::Tensor x;           // [n, in], in oneDNN's layout when it is there
  torch::Tensor transposed;  // [in, n], contiguous

  static WideInput Of(const torch::Tensor& x) {
    return {at::hasMKLDNN() ? x.contiguous().to_mkldnn() : x, x.t().contiguous()};
  }
};

// x · Wᵀ for data x: the backward pass is the one product dL/dW = gᵀ x.
struct WideLinear : torch::autograd::Function<WideLinear> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, torch::Tensor w, const WideInput* x) {
    ctx->saved_data["transposed"] = x->transposed;
    return ProductWithTransposed(x->x, w);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad) {
    return {ProductWithTransposed(grad[0].t(), ctx->saved_data["transposed"].toTensor()), torch::Tensor()};
  }
};

// x · Wᵀ with oneDNN's products forward and backward, for the hidden layers (ATLAS's overhead
// dominates their small products too).
struct Linear : torch::autograd::Function<Linear> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, torch::Tensor x, torch::Tensor w) {
    ctx->save_for_backward({x, w});
    return ProductWithTransposed(x, w);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& x = saved[0];
    const torch::Tensor& w = saved[1];
    const torch::Tensor& g = grad[0];
    torch::Tensor dx;
    if (ctx->needs_input_grad(0)) dx = ProductWithTransposed(g, w.t());
    return {dx, ProductWithTransposed(g.t(), x.t())};
  }
};

// A multilayer perceptron as plain tensors rather than torch::nn modules, whose constructors draw
// their initial weights from torch's global generator (whatever else ran before would change them).
// The first layer acts on [wide, narrow]: `wide` (the data: conditions, and the actions in the
// encoder) needs no gradient, `narrow` (the decoder's z) does; its weight is kept as two tensors.
struct Mlp {
  torch::Tensor first_wide;    // [hidden, wide_in]
  torch::Tensor first_narrow;  // [hidden, narrow_in], undefined when narrow_in is 0
  std::vector<torch::Tensor> weights;  // [out, in] per layer; weights[0] is unused (the split one)
  std::vector<torch::Tensor> biases;   // [out] per layer

  torch::Tensor Forward(const WideInput& wide, const torch::Tensor& narrow = {}) const {
    torch::Tensor h = WideLinear::apply(first_wide, &wide) + biases[0];
    if (first_narrow.defined()) h = h + Linear::apply(narrow, first_narrow);
    for (std::size_t i = 1; i < biases.size(); ++i) {
      h = Linear::apply(torch::relu(h), weights[i]) + biases[i];
    }
    return h;
  }

  std::vector<torch::Tensor> Parameters() const {
    std::vector<torch::Tensor> p = {first_wide};
    if (first_narrow.defined()) p.push_back(first_narrow);
    for (std::size_t i = 0; i < biases.size(); ++i) {
      if (i > 0) p.push_back(weights[i]);
      p.push_back(biases[i]);
    }
    return p;
  }
};

// `layers` linear layers [wide_in + narrow_in] → hidden → … → hidden → out, initialised as
// torch.nn.Linear does (weights and biases uniform in ±1/sqrt(fan_in)) but from `generator`.
Mlp MakeMlp(int wide_in, int narrow_in, int hidden, int out, int layers, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  auto uniform = [&generator](std::vector<std::int64_t> shape, int fan_in) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    return torch::empty(shape, torch::kFloat).uniform_(-bound, bound, generator).requires_grad_();
  };
  Mlp mlp;
  mlp.first_wide = uniform({hidden, wide_in}, wide_in + narrow_in);
  if (narrow_in > 0) mlp.first_narrow = uniform({hidden, narrow_in}, wide_in + narrow_in);
  mlp.weights.emplace_back();
  mlp.biases.push_back(uniform({hidden}, wide_in + narrow_in));
  for (int i = 1; i < layers; ++i) {
    const int fan_out = i + 1 == layers ? out : hidden;
    mlp.weights.push_back(uniform({fan_out, hidden}, hidden));
    mlp.biases.push_back(uniform({fan_out}, hidden));
  }
  return mlp;
}

// Adam (Kingma and Ba; PyTorch's defaults β = (0.9, 0.999), ε = 1e-8) in one pass per parameter,
// where torch::optim::Adam makes seven passes and allocates (what that cost on the wide first
// layers: docs/learner.md, "Overhead per iteration"). Every path does the same IEEE operations in
// the same order (no fused multiply-add), so the vector and scalar paths give the same bits.
struct AdamStep {
  float beta1, beta2, step_size, inv_sqrt_bias2, eps;

  void Scalar(float* p, float* m, float* v, const float* g, std::int64_t begin, std::int64_t n) const {
    for (std::int64_t j = begin; j < n; ++j) {
      m[j] = beta1 * m[j] + (1.0f - beta1) * g[j];
      v[j] = beta2 * v[j] + (1.0f - beta2) * (g[j] * g[j]);
      p[j] = p[j] - step_size * m[j] / (std::sqrt(v[j]) * inv_sqrt_bias2 + eps);
    }
  }

  __attribute__((target("avx"))) void Avx(float* p, float* m, float* v, const float* g, std::int64_t n) const {
    const __m256 b1 = _mm256_set1_ps(beta1), c1 = _mm256_set1_ps(1.0f - beta1);
    const __m256 b2 = _mm256_set1_ps(beta2), c2 = _mm256_set1_ps(1.0f - beta2);
    const __m256 s = _mm256_set1_ps(step_size), k = _mm256_set1_ps(inv_sqrt_bias2), e = _mm256_set1_ps(eps);
    std::int64_t j = 0;
    for (; j + 8 <= n; j += 8) {
      const __m256 gj = _mm256_loadu_ps(g + j);
      const __m256 mj = _mm256_add_ps(_mm256_mul_ps(b1, _mm256_loadu_ps(m + j)), _mm256_mul_ps(c1, gj));
      const __m256 vj = _mm256_add_ps(_mm256_mul_ps(b2, _mm256_loadu_ps(v + j)),
                                      _mm256_mul_ps(c2, _mm256_mul_ps(gj, gj)));
      const __m256 denom = _mm256_add_ps(_mm256_mul_ps(_mm256_sqrt_ps(vj), k), e);
      _mm256_storeu_ps(m + j, mj);
      _mm256_storeu_ps(v + j, vj);
      _mm256_storeu_ps(p + j, _mm256_sub_ps(_mm256_loadu_ps(p + j), _mm256_div_ps(_mm256_mul_ps(s, mj), denom)));
    }
    Scalar(p, m, v, g, j, n);
  }

  void Apply(float* p, float* m, float* v, const float* g, std::int64_t n) const {
    // 8 lanes: the pass is bound by memory, wider vectors gain little.
    static const bool avx = __builtin_cpu_supports("avx");
    if (avx) {
      Avx(p, m, v, g, n);
    } else {
      Scalar(p, m, v, g, 0, n);
    }
  }
};

class Adam {
 public:
  Adam(std::vector<torch::Tensor> parameters, double learning_rate)
      : parameters_(std::move(parameters)), learning_rate_(learning_rate) {
    for (const torch::Tensor& p : parameters_) {
      m_.push_back(torch::zeros_like(p));
      v_.push_back(torch::zeros_like(p));
    }
  }

  // One update from the parameters' gradients, which it then clears (the next backward pass
  // writes fresh ones rather than adding to these).
  void Step() {
    constexpr double kBeta1 = 0.9, kBeta2 = 0.999;
    ++t_;
    const AdamStep step{static_cast<float>(kBeta1), static_cast<float>(kBeta2),
                        static_cast<float>(learning_rate_ / (1.0 - std::pow(kBeta1, t_))),
                        static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(kBeta2, t_))), 1e-8f};
    for (std::size_t i = 0; i < parameters_.size(); ++i) {
      torch::Tensor& p = parameters_[i];
      if (!p.grad().defined()) continue;
      const torch::Tensor g = p.grad().contiguous();
      step.Apply(p.data_ptr<float>(), m_[i].data_ptr<float>(), v_[i].data_ptr<float>(), g.data_ptr<float>(),
                 p.numel());
      p.mutable_grad().reset();
    }
  }

 private:
  std::vector<torch::Tensor> parameters_, m_, v_;
  double learning_rate_;
  int t_ = 0;
};

torch::Tensor ToTensor(const Eigen::MatrixXf& m) {
  torch::Tensor t = torch::empty({m.rows(), m.cols()}, torch::kFloat);
  Eigen::Map<RowMajorMatrixXf>(t.data_ptr<float>(), m.rows(), m.cols()) = m;
  return t;
}

torch::Tensor RowToTensor(const Eigen::VectorXf& v) {
  torch::Tensor t = torch::empty({1, v.size()}, torch::kFloat);
  Eigen::Map<Eigen::VectorXf>(t.data_ptr<float>(), v.size()) = v;
  return t;
}

Eigen::VectorXf ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return Eigen::Map<const Eigen::VectorXf>(c.data_ptr<float>(), c.numel());
}

void CheckDims(const char* who, int condition_dim, int action_dim) {
  if (condition_dim < 1 || action_dim < 1) {
    throw std::invalid_argument(std::string(who) + ": condition_dim and action_dim must be >= 1, got " +
                                std::to_string(condition_dim) + " and " + std::to_string(action_dim));
  }
}

void CheckOptions(const char* who, const CvaeOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
}

void CheckRows(const char* who, const Eigen::MatrixXf& conditions, const Eigen::MatrixXf& actions,
               int condition_dim, int action_dim) {
  auto shape = [](const Eigen::MatrixXf& m) {
    return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
  };
  if (conditions.rows() < 1) throw std::invalid_argument(std::string(who) + ": Fit needs at least 1 row, got 0");
  if (conditions.cols() != condition_dim) {
    throw std::invalid_argument(std::string(who) + ": conditions must be N x " + std::to_string(condition_dim) +
                                ", got " + shape(conditions));
  }
  if (actions.rows() != conditions.rows() || actions.cols() != action_dim) {
    throw std::invalid_argument(std::string(who) + ": actions must be " + std::to_string(conditions.rows()) +
                                " x " + std::to_string(action_dim) + " (one row per condition), got " +
                                shape(actions));
  }
  if (!conditions.allFinite() || !actions.allFinite()) {
    throw std::invalid_argument(std::string(who) + ": conditions and actions must be finite");
  }
}

void CheckCondition(const char* who, const Eigen::VectorXf& condition, int condition_dim) {
  if (condition.size() != condition_dim) {
    throw std::invalid_argument(std::string(who) + ": condition must have " + std::to_string(condition_dim) +
                                " entries, got " + std::to_string(condition.size()));
  }
  if (!condition.allFinite()) throw std::invalid_argument(std::string(who) + ": condition must be finite");
}

// Adam over shuffled minibatches of `n` rows; `loss(rows, generator)` is the mean loss over those
// rows, where undefined `rows` means all rows in order: when one minibatch holds every row its
// order does not matter (up to rounding), and the loss can reuse inputs built once. A fresh Adam
// per call: the weights are the whole state between calls, so a saved and reloaded policy trains
// on exactly as the original would. Returns the last epoch's loss, averaged over its rows.
template <typename Loss>
double Train(const std::vector<torch::Tensor>& parameters, std::int64_t n, const CvaeOptions& options,
             std::uint64_t seed, const Loss& loss) {
  UseOneThread();
  KeepBuffersInTheHeap();
  at::Generator generator = MakeGenerator(seed);
  Adam adam(parameters, options.learning_rate);
  double epoch_loss = 0.0;
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    const torch::Tensor order = n > options.batch ? torch::randperm(n, generator, torch::kLong) : torch::Tensor();
    double sum = 0.0;
    for (std::int64_t begin = 0; begin < n; begin += options.batch) {
      const std::int64_t m = std::min<std::int64_t>(options.batch, n - begin);
      const torch::Tensor value = loss(order.defined() ? order.narrow(0, begin, m) : torch::Tensor(), generator);
      value.backward();
      adam.Step();
      sum += value.item<double>() * static_cast<double>(m);
    }
    epoch_loss = sum / static_cast<double>(n);
  }
  return epoch_loss;
}

torch::Tensor Rows(const torch::Tensor& t, const torch::Tensor& rows) {
  return rows.defined() ? t.index_select(0, rows) : t;
}

// The file format (native byte order, little-endian on our machines): magic, format version,
// kind, dimensions, options, the tensors (rank, sizes, float data), then an FNV-1a hash of all the
// preceding bytes, so that a truncated or damaged file is refused rather than half-read.
constexpr char kMagic[8] = {'W', 'H', 'I', 'R', 'L', 'P', 'O', 'L'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kKindCvae = 1;
constexpr std::uint32_t kKindRegression = 2;

std::uint64_t Fnv1a(const char* data, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void Put(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }

  void PutTensor(const torch::Tensor& t) {
    const torch::Tensor c = t.detach().contiguous();
    Put(static_cast<std::uint32_t>(c.dim()));
    for (std::int64_t s : c.sizes()) Put(s);
    bytes_.append(reinterpret_cast<const char*>(c.data_ptr<float>()), sizeof(float) * c.numel());
  }

  void PutOptions(const CvaeOptions& o) {
    Put<std::int32_t>(o.hidden);
    Put<std::int32_t>(o.layers);
    Put<std::int32_t>(o.latent);
    Put<double>(o.kl_weight);
    Put<std::int32_t>(o.epochs);
    Put<std::int32_t>(o.batch);
    Put<double>(o.learning_rate);
  }

  // Through a temporary and a rename (the helper writes bytes as they are).
  void WriteTo(const std::filesystem::path& path) {
    Put(Fnv1a(bytes_.data(), bytes_.size()));
    WriteTextFileAtomically(path, bytes_);
  }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(const std::filesystem::path& path) : path_(path) {
    if (!std::filesystem::is_regular_file(path)) Fail("policy file does not exist");
    std::ifstream f(path, std::ios::binary);
    if (!f) Fail("cannot open for reading");
    bytes_.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (f.bad()) Fail("read failed");
    if (bytes_.size() < sizeof(kMagic) + sizeof(std::uint64_t) ||
        std::memcmp(bytes_.data(), kMagic, sizeof(kMagic)) != 0) {
      Fail("not a whirl policy file");
    }
    std::uint64_t stored = 0;
    end_ = bytes_.size() - sizeof(stored);
    std::memcpy(&stored, bytes_.data() + end_, sizeof(stored));
    if (stored != Fnv1a(bytes_.data(), end_)) Fail("corrupt or truncated policy file (checksum mismatch)");
    pos_ = sizeof(kMagic);
  }

  template <typename T>
  T Get() {
    if (end_ - pos_ < sizeof(T)) Fail("corrupt policy file (ends early)");
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  CvaeOptions GetOptions() {
    CvaeOptions o;
    o.hidden = Get<std::int32_t>();
    o.layers = Get<std::int32_t>();
    o.latent = Get<std::int32_t>();
    o.kl_weight = Get<double>();
    o.epochs = Get<std::int32_t>();
    o.batch = Get<std::int32_t>();
    o.learning_rate = Get<double>();
    std::string why;
    if (!o.IsValid(&why)) Fail("corrupt policy file (" + why + ")");
    return o;
  }

  // Copies the next tensor into `t`, which must have its shape.
  void GetInto(torch::Tensor& t) {
    const auto rank = Get<std::uint32_t>();
    if (rank != static_cast<std::uint32_t>(t.dim())) Fail("corrupt policy file (tensor rank)");
    for (std::int64_t expected : t.sizes()) {
      if (Get<std::int64_t>() != expected) Fail("corrupt policy file (tensor shape does not match the options)");
    }
    const std::size_t size = sizeof(float) * static_cast<std::size_t>(t.numel());
    if (end_ - pos_ < size) Fail("corrupt policy file (ends early)");
    torch::NoGradGuard no_grad;
    std::memcpy(t.data_ptr<float>(), bytes_.data() + pos_, size);
    pos_ += size;
  }

  void GetInto(const Mlp& mlp) {
    for (torch::Tensor t : mlp.Parameters()) GetInto(t);
  }

  void ExpectEnd() {
    if (pos_ != end_) Fail("corrupt policy file (extra bytes)");
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(path_.string() + ": " + what);
  }

 private:
  std::filesystem::path path_;
  std::string bytes_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
};

// Magic, version and kind; returns (condition_dim, action_dim, options).
std::tuple<int, int, CvaeOptions> ReadHeader(Reader& r, std::uint32_t kind, const char* kind_name) {
  if (r.Get<std::uint32_t>() != kVersion) r.Fail("unsupported policy file version");
  if (r.Get<std::uint32_t>() != kind) r.Fail(std::string("does not hold a ") + kind_name);
  const int condition_dim = r.Get<std::int32_t>();
  const int action_dim = r.Get<std::int32_t>();
  if (condition_dim < 1 || action_dim < 1) r.Fail("corrupt policy file (dimensions)");
  return {condition_dim, action_dim, r.GetOptions()};
}

}  // namespace

bool CvaeOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (hidden < 1) return fail("cvae: hidden must be >= 1, got " + std::to_string(hidden));
  if (layers < 2) return fail("cvae: layers must be >= 2, got " + std::to_string(layers));
  if (latent < 1) return fail("cvae: latent must be >= 1, got " + std::to_string(latent));
  if (!(kl_weight >= 0.0) || !std::isfinite(kl_weight)) {
    return fail("cvae: kl_weight must be finite and >= 0, got " + std::to_string(kl_weight));
  }
  if (epochs < 1) return fail("cvae: epochs must be >= 1, got " + std::to_string(epochs));
  if (batch < 1) return fail("cvae: batch must be >= 1, got " + std::to_string(batch));
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate)) {
    return fail("cvae: learning_rate must be finite and > 0, got " + std::to_string(learning_rate));
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// CvaePolicy

struct CvaePolicy::Impl {
  int condition_dim = 0;
  int action_dim = 0;
  CvaeOptions options;
  Mlp encoder;  // [c, x] → [mean, log-variance] of z
  Mlp decoder;  // [c, z] → x

  Impl(int condition_dim_in, int action_dim_in, const CvaeOptions& options_in, std::uint64_t seed)
      : condition_dim(condition_dim_in), action_dim(action_dim_in), options(options_in) {
    at::Generator generator = MakeGenerator(seed);
    encoder = MakeMlp(condition_dim + action_dim, 0, options.hidden, 2 * options.latent, options.layers, generator);
    decoder = MakeMlp(condition_dim, options.latent, options.hidden, action_dim, options.layers, generator);
  }

  std::vector<torch::Tensor> Parameters() const {
    std::vector<torch::Tensor> p = encoder.Parameters();
    for (const torch::Tensor& t : decoder.Parameters()) p.push_back(t);
    return p;
  }
};

CvaePolicy::CvaePolicy(int condition_dim, int action_dim, const CvaeOptions& options, std::uint64_t seed) {
  CheckOptions("CvaePolicy", options);
  CheckDims("CvaePolicy", condition_dim, action_dim);
  UseOneThread();
  impl_ = std::make_unique<Impl>(condition_dim, action_dim, options, seed);
}

CvaePolicy::CvaePolicy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CvaePolicy::~CvaePolicy() = default;
CvaePolicy::CvaePolicy(CvaePolicy&&) noexcept = default;
CvaePolicy& CvaePolicy::operator=(CvaePolicy&&) noexcept = default;

double CvaePolicy::Fit(const Eigen::MatrixXf& conditions, const Eigen::MatrixXf& actions, std::uint64_t seed) {
  CheckRows("CvaePolicy::Fit", conditions, actions, impl_->condition_dim, impl_->action_dim);
  const Impl& m = *impl_;
  const std::int64_t latent = m.options.latent;
  const double kl_weight = m.options.kl_weight;
  const torch::Tensor c_all = ToTensor(conditions);
  const torch::Tensor x_all = ToTensor(actions);
  const torch::Tensor cx_all = torch::cat({c_all, x_all}, 1);
  const WideInput c_all_wide = WideInput::Of(c_all), cx_all_wide = WideInput::Of(cx_all);
  auto loss = [&](const torch::Tensor& rows, at::Generator& generator) {
    const torch::Tensor c = Rows(c_all, rows);
    const torch::Tensor x = Rows(x_all, rows);
    const WideInput c_wide = rows.defined() ? WideInput::Of(c) : c_all_wide;
    const WideInput cx_wide = rows.defined() ? WideInput::Of(Rows(cx_all, rows)) : cx_all_wide;
    const torch::Tensor q = m.encoder.Forward(cx_wide);
    const torch::Tensor mean = q.narrow(1, 0, latent);
    const torch::Tensor log_var = q.narrow(1, latent, latent);
    const torch::Tensor eps = torch::randn({c.size(0), latent}, generator, torch::kFloat);
    const torch::Tensor z = mean + torch::exp(0.5 * log_var) * eps;
    const torch::Tensor x_hat = m.decoder.Forward(c_wide, z);
    // KL(N(mean, exp(log_var)) || N(0, I)): summed over the latent, averaged over the batch.
    const torch::Tensor kl = (-0.5 * (1.0 + log_var - mean.square() - log_var.exp())).sum(1).mean();
    return torch::mse_loss(x_hat, x) + kl_weight * kl;
  };
  return Train(m.Parameters(), conditions.rows(), m.options, seed, loss);
}

Eigen::VectorXf CvaePolicy::Sample(const Eigen::VectorXf& condition, std::uint64_t seed) const {
  CheckCondition("CvaePolicy::Sample", condition, impl_->condition_dim);
  UseOneThread();
  torch::NoGradGuard no_grad;
  at::Generator generator = MakeGenerator(seed);
  const torch::Tensor z = torch::randn({1, impl_->options.latent}, generator, torch::kFloat);
  return ToVector(impl_->decoder.Forward(WideInput::Of(RowToTensor(condition)), z));
}

int CvaePolicy::condition_dim() const { return impl_->condition_dim; }
int CvaePolicy::action_dim() const { return impl_->action_dim; }
const CvaeOptions& CvaePolicy::options() const { return impl_->options; }

void CvaePolicy::Save(const std::filesystem::path& path) const {
  Writer w;
  w.Put(kMagic);
  w.Put(kVersion);
  w.Put(kKindCvae);
  w.Put<std::int32_t>(impl_->condition_dim);
  w.Put<std::int32_t>(impl_->action_dim);
  w.PutOptions(impl_->options);
  for (const torch::Tensor& t : impl_->Parameters()) w.PutTensor(t);
  w.WriteTo(path);
}

CvaePolicy CvaePolicy::Load(const std::filesystem::path& path) {
  Reader r(path);
  const auto [condition_dim, action_dim, options] = ReadHeader(r, kKindCvae, "CVAE policy");
  // The seed does not matter: every weight is overwritten.
  auto impl = std::make_unique<Impl>(condition_dim, action_dim, options, 0);
  r.GetInto(impl->encoder);
  r.GetInto(impl->decoder);
  r.ExpectEnd();
  return CvaePolicy(std::move(impl));
}

// ---------------------------------------------------------------------------------------------
// RegressionPolicy

struct RegressionPolicy::Impl {
  int condition_dim = 0;
  int action_dim = 0;
  CvaeOptions options;
  Mlp mlp;  // c → x

  Impl(int condition_dim_in, int action_dim_in, const CvaeOptions& options_in, std::uint64_t seed)
      : condition_dim(condition_dim_in), action_dim(action_dim_in), options(options_in) {
    at::Generator generator = MakeGenerator(seed);
    mlp = MakeMlp(condition_dim, 0, options.hidden, action_dim, options.layers, generator);
  }

  std::vector<torch::Tensor> Parameters() const {
    return mlp.Parameters();
  }
};

RegressionPolicy::RegressionPolicy(int condition_dim, int action_dim, const CvaeOptions& options,
                                   std::uint64_t seed) {
  CheckOptions("RegressionPolicy", options);
  CheckDims("RegressionPolicy", condition_dim, action_dim);
  UseOneThread();
  impl_ = std::make_unique<Impl>(condition_dim, action_dim, options, seed);
}

RegressionPolicy::RegressionPolicy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RegressionPolicy::~RegressionPolicy() = default;
RegressionPolicy::RegressionPolicy(RegressionPolicy&&) noexcept = default;
RegressionPolicy& RegressionPolicy::operator=(RegressionPolicy&&) noexcept = default;

double RegressionPolicy::Fit(const Eigen::MatrixXf& conditions, const Eigen::MatrixXf& actions,
                             std::uint64_t seed) {
  CheckRows("RegressionPolicy::Fit", conditions, actions, impl_->condition_dim, impl_->action_dim);
  const Mlp& mlp = impl_->mlp;
  const torch::Tensor c_all = ToTensor(conditions);
  const torch::Tensor x_all = ToTensor(actions);
  const WideInput c_all_wide = WideInput::Of(c_all);
  auto loss = [&](const torch::Tensor& rows, at::Generator&) {
    const WideInput c = rows.defined() ? WideInput::Of(Rows(c_all, rows)) : c_all_wide;
    return torch::mse_loss(mlp.Forward(c), Rows(x_all, rows));
  };
  return Train(impl_->Parameters(), conditions.rows(), impl_->options, seed, loss);
}

Eigen::VectorXf RegressionPolicy::Predict(const Eigen::VectorXf& condition) const {
  CheckCondition("RegressionPolicy::Predict", condition, impl_->condition_dim);
  UseOneThread();
  torch::NoGradGuard no_grad;
  return ToVector(impl_->mlp.Forward(WideInput::Of(RowToTensor(condition))));
}

void RegressionPolicy::Save(const std::filesystem::path& path) const {
  Writer w;
  w.Put(kMagic);
  w.Put(kVersion);
  w.Put(kKindRegression);
  w.Put<std::int32_t>(impl_->condition_dim);
  w.Put<std::int32_t>(impl_->action_dim);
  w.PutOptions(impl_->options);
  for (const torch::Tensor& t : impl_->Parameters()) w.PutTensor(t);
  w.WriteTo(path);
}

RegressionPolicy RegressionPolicy::Load(const std::filesystem::path& path) {
  Reader r(path);
  const auto [condition_dim, action_dim, options] = ReadHeader(r, kKindRegression, "regression policy");
  auto impl = std::make_unique<Impl>(condition_dim, action_dim, options, 0);
  r.GetInto(impl->mlp);
  r.ExpectEnd();
  return RegressionPolicy(std::move(impl));
}

}  // namespace whirl::learner
