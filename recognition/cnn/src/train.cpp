// Training (the verbs of train.hpp) and evaluation.
#include "afeis/cnn/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "afeis/cnn/random.hpp"
#include "parallel.hpp"

namespace afeis::cnn {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Status check_fit(const Network& net, const Dataset& data, const char* what) {
  const Shape s = data.shape();
  if (s != net.input_shape())
    return Error{std::string(what) + " images are " + to_string(s) + ", the network reads " +
                 to_string(net.input_shape())};
  if (static_cast<int>(data.class_names().size()) != net.classes())
    return Error{std::string(what) + " has " + std::to_string(data.class_names().size()) +
                 " classes, the network " + std::to_string(net.classes()) + " outputs"};
  return Status::Ok();
}

int argmax(const float* p, int k) { return static_cast<int>(std::max_element(p, p + k) - p); }

// Evaluation on a pool: tasks of kEvalChunk samples, each writing its own
// slots; the sums are taken in sample order afterwards.
constexpr int kEvalChunk = 32;

Result<Evaluation> evaluate_on(detail::ThreadPool& pool, std::vector<Activations<float>>& acts,
                               const Network& net, const Dataset& data) {
  Status fit = check_fit(net, data, "dataset");
  if (!fit.ok()) return Error{fit.message()};
  const size_t n = data.size();
  const int k = net.classes();
  const size_t in_size = static_cast<size_t>(net.input_shape().size());
  Evaluation e;
  e.samples = n;
  e.classes = k;
  e.labels.assign(n, 0);
  e.predicted.assign(n, 0);
  e.confidence.assign(n, 0.0f);
  std::vector<float> losses(n, 0.0f);
  const size_t tasks = (n + kEvalChunk - 1) / kEvalChunk;
  std::vector<Status> status(tasks);
  struct Scratch {
    std::vector<uint8_t> pixels;
    std::vector<float> in;
  };
  std::vector<Scratch> scratch(acts.size());
  pool.run(tasks, [&](size_t t, int worker) {
    Scratch& sc = scratch[worker];
    sc.pixels.resize(in_size);
    sc.in.resize(in_size * kEvalChunk);
    const size_t first = t * kEvalChunk;
    const int m = static_cast<int>(std::min<size_t>(kEvalChunk, n - first));
    for (int i = 0; i < m; ++i) {
      Status st = data.get(first + i, sc.pixels.data(), &e.labels[first + i]);
      if (!st.ok()) {
        status[t] = st;
        return;
      }
      const int label = e.labels[first + i];
      if (label < 0 || label >= k) {
        status[t] = Error{"sample " + std::to_string(first + i) + ": label " +
                          std::to_string(label) + " outside the " + std::to_string(k) + " classes"};
        return;
      }
      float* x = sc.in.data() + i * in_size;
      for (size_t j = 0; j < in_size; ++j) x[j] = sc.pixels[j] ? 1.0f : 0.0f;
    }
    Activations<float>& a = acts[worker];
    net.forward(m, sc.in.data(), &a);
    const float* logits = a.out[net.layer_count() - 2].data();
    for (int i = 0; i < m; ++i) {
      const float* p = a.probs() + static_cast<size_t>(i) * k;
      const int best = argmax(p, k);
      e.predicted[first + i] = best;
      e.confidence[first + i] = p[best];
      losses[first + i] = cross_entropy_forward(1, k, logits + static_cast<size_t>(i) * k,
                                                &e.labels[first + i]);
    }
  });
  for (const Status& st : status)
    if (!st.ok()) return Error{st.message()};
  e.confusion.assign(static_cast<size_t>(k) * k, 0);
  double loss = 0.0;
  size_t correct = 0;
  for (size_t i = 0; i < n; ++i) {
    ++e.confusion[static_cast<size_t>(e.labels[i]) * k + e.predicted[i]];
    correct += e.labels[i] == e.predicted[i];
    loss += losses[i];
  }
  if (n > 0) {
    e.accuracy = static_cast<double>(correct) / static_cast<double>(n);
    e.loss = loss / static_cast<double>(n);
  }
  return e;
}

}  // namespace

std::vector<double> Evaluation::class_error() const {
  std::vector<double> err(classes, 0.0);
  for (int c = 0; c < classes; ++c) {
    int64_t total = 0;
    for (int p = 0; p < classes; ++p) total += confusion[static_cast<size_t>(c) * classes + p];
    const int64_t right = confusion[static_cast<size_t>(c) * classes + c];
    if (total > 0) err[c] = static_cast<double>(total - right) / static_cast<double>(total);
  }
  return err;
}

Result<Evaluation> evaluate(const Network& net, const Dataset& data, int threads) {
  detail::ThreadPool pool(detail::resolve_threads(threads));
  std::vector<Activations<float>> acts(pool.threads());
  for (auto& a : acts) a.reserve(net, kEvalChunk);
  return evaluate_on(pool, acts, net, data);
}

// ---------------------------------------------------------------------------

struct Trainer::State {
  Network* net = nullptr;
  const Dataset* data = nullptr;
  TrainOptions opt;
  std::unique_ptr<detail::ThreadPool> pool;
  std::vector<size_t> train_indices;           // into *data
  std::unique_ptr<DatasetView> split_view;     // validation held out of *data
  const Dataset* validation = nullptr;
  size_t in_size = 0;

  // The loaded batch.
  int batch_n = 0;
  std::vector<size_t> order;                   // this epoch's permutation of train_indices
  int order_epoch = -1;
  std::vector<float> batch_in;                 // (B, 1, H, W)
  std::vector<int> batch_labels;               // (B)
  std::vector<Status> chunk_status;
  // Per worker: activations and scratch; per chunk: gradient, loss, correct.
  std::vector<Activations<float>> acts;
  std::vector<std::vector<uint8_t>> pixels;    // per worker: image + 2 augment scratch
  std::vector<std::vector<float>> chunk_grad;
  std::vector<double> chunk_loss;
  std::vector<int> chunk_correct;

  std::vector<float> grad, m, v;
  std::vector<bool> decay;
  size_t first_trainable = 0;  // parameters before it belong to frozen layers
  int64_t step = 0;
  double beta1_t = 1.0, beta2_t = 1.0;
  float loss = 0.0f, accuracy = 0.0f;

  int chunks() const { return (batch_n + opt.chunk_size - 1) / opt.chunk_size; }
};

Trainer::Trainer(std::unique_ptr<State> state) : s_(std::move(state)) {}
Trainer::Trainer(Trainer&&) noexcept = default;
Trainer& Trainer::operator=(Trainer&&) noexcept = default;
Trainer::~Trainer() = default;

Result<Trainer> Trainer::create(Network* net, const Dataset& data, const TrainOptions& o) {
  if (o.epochs < 1) return Error{"epochs must be at least 1, not " + std::to_string(o.epochs)};
  if (o.batch_size < 1 || o.chunk_size < 1)
    return Error{"batch size and chunk size must be at least 1"};
  if (!(o.learning_rate > 0.0f)) return Error{"the learning rate must be positive"};
  if (o.weight_decay < 0.0f) return Error{"the weight decay must not be negative"};
  if (o.validation_fraction < 0.0f || o.validation_fraction >= 1.0f)
    return Error{"the validation fraction must be in [0, 1)"};
  if (o.frozen_layers < 0 || o.frozen_layers >= net->layer_count())
    return Error{"frozen layers must be in [0, " + std::to_string(net->layer_count()) + "), not " +
                 std::to_string(o.frozen_layers)};
  Status fit = check_fit(*net, data, "training data");
  if (!fit.ok()) return Error{fit.message()};
  if (o.validation != nullptr) {
    fit = check_fit(*net, *o.validation, "validation data");
    if (!fit.ok()) return Error{fit.message()};
  }

  auto s = std::make_unique<State>();
  s->net = net;
  s->data = &data;
  s->opt = o;
  s->pool = std::make_unique<detail::ThreadPool>(detail::resolve_threads(o.threads));
  s->in_size = static_cast<size_t>(net->input_shape().size());

  // The split: a seeded permutation, the first share held out.
  std::vector<size_t> all(data.size());
  std::iota(all.begin(), all.end(), size_t{0});
  size_t held = 0;
  if (o.validation == nullptr && o.validation_fraction > 0.0f) {
    Rng rng(mix_seed(o.seed, 0x5EED5EEDull));
    for (size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[rng.below(i)]);
    held = static_cast<size_t>(std::floor(static_cast<double>(all.size()) * o.validation_fraction));
    std::vector<size_t> val(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(held));
    std::sort(val.begin(), val.end());
    s->split_view = std::make_unique<DatasetView>(data, std::move(val));
    s->validation = s->split_view.get();
  } else {
    s->validation = o.validation;
  }
  s->train_indices.assign(all.begin() + static_cast<std::ptrdiff_t>(held), all.end());
  std::sort(s->train_indices.begin(), s->train_indices.end());
  if (s->train_indices.empty()) return Error{"no training samples (dataset has " +
                                             std::to_string(data.size()) + ")"};

  const int threads = s->pool->threads();
  s->acts.resize(threads);
  for (auto& a : s->acts) a.reserve(*net, std::max(o.chunk_size, kEvalChunk));
  s->pixels.assign(threads, std::vector<uint8_t>(3 * s->in_size));
  const int max_chunks = (o.batch_size + o.chunk_size - 1) / o.chunk_size;
  s->chunk_grad.assign(max_chunks, std::vector<float>(net->param_count()));
  s->chunk_loss.assign(max_chunks, 0.0);
  s->chunk_correct.assign(max_chunks, 0);
  s->chunk_status.resize(max_chunks);
  s->batch_in.resize(static_cast<size_t>(o.batch_size) * s->in_size);
  s->batch_labels.resize(o.batch_size);
  s->grad.assign(net->param_count(), 0.0f);
  s->m.assign(net->param_count(), 0.0f);
  s->v.assign(net->param_count(), 0.0f);
  s->decay = net->weight_mask();
  // Layers are laid out in order in params(): the frozen ones are a prefix.
  for (int i = 0; i < o.frozen_layers; ++i) {
    const ParamRange& r = net->ranges()[static_cast<size_t>(i)];
    s->first_trainable = std::max({s->first_trainable, r.weight_offset + r.weight_count, r.bias_offset + r.bias_count});
  }
  return Trainer(std::move(s));
}

int Trainer::batches_per_epoch() const {
  const size_t n = s_->train_indices.size(), b = static_cast<size_t>(s_->opt.batch_size);
  return static_cast<int>((n + b - 1) / b);
}
int64_t Trainer::step() const { return s_->step; }
float Trainer::batch_loss() const { return s_->loss; }
float Trainer::batch_accuracy() const { return s_->accuracy; }
const std::vector<float>& Trainer::gradient() const { return s_->grad; }
size_t Trainer::train_size() const { return s_->train_indices.size(); }
size_t Trainer::validation_size() const { return s_->validation ? s_->validation->size() : 0; }

float Trainer::learning_rate_at(int64_t step) const {
  const TrainOptions& o = s_->opt;
  const double total = static_cast<double>(o.epochs) * batches_per_epoch();
  const double warm = std::max(0.0, static_cast<double>(o.warmup_epochs) * batches_per_epoch());
  const double t = static_cast<double>(step);
  if (t < warm) return static_cast<float>(o.learning_rate * (t + 1.0) / (warm + 1.0));
  const double span = std::max(1.0, total - warm);
  const double progress = std::min(1.0, (t - warm) / span);
  const double floor = o.final_lr_fraction;
  const double f = floor + (1.0 - floor) * 0.5 * (1.0 + std::cos(3.141592653589793 * progress));
  return static_cast<float>(o.learning_rate * f);
}

Status Trainer::load_batch(int epoch, int batch) {
  State& s = *s_;
  if (s.order_epoch != epoch) {
    s.order = s.train_indices;
    Rng rng(mix_seed(s.opt.seed, 0xE90C0000ull + static_cast<uint64_t>(epoch)));
    for (size_t i = s.order.size(); i > 1; --i) std::swap(s.order[i - 1], s.order[rng.below(i)]);
    s.order_epoch = epoch;
  }
  const size_t first = static_cast<size_t>(batch) * s.opt.batch_size;
  if (first >= s.order.size())
    return Error{"batch " + std::to_string(batch) + " beyond the epoch's " +
                 std::to_string(batches_per_epoch()) + " batches"};
  s.batch_n = static_cast<int>(std::min<size_t>(s.opt.batch_size, s.order.size() - first));
  const Shape shape = s.net->input_shape();
  const uint64_t epoch_seed = mix_seed(s.opt.seed, 0xA0600000ull + static_cast<uint64_t>(epoch));
  const int chunks = s.chunks();
  s.pool->run(chunks, [&](size_t c, int worker) {
    uint8_t* px = s.pixels[worker].data();
    s.chunk_status[c] = Status::Ok();
    const int begin = static_cast<int>(c) * s.opt.chunk_size;
    const int end = std::min(s.batch_n, begin + s.opt.chunk_size);
    for (int i = begin; i < end; ++i) {
      const size_t index = s.order[first + i];
      int label = 0;
      Status st = s.data->get(index, px, &label);
      if (!st.ok()) {
        s.chunk_status[c] = st;
        return;
      }
      if (label < 0 || label >= s.net->classes()) {
        s.chunk_status[c] = Error{"sample " + std::to_string(index) + ": label " +
                                  std::to_string(label) + " outside the classes"};
        return;
      }
      s.batch_labels[i] = label;
      augment(s.opt.augment, mix_seed(epoch_seed, index), shape.w, shape.h, px,
              s.batch_in.data() + static_cast<size_t>(i) * s.in_size, px + s.in_size);
    }
  });
  for (int c = 0; c < chunks; ++c)
    if (!s.chunk_status[c].ok()) return Error{s.chunk_status[c].message()};
  return Status::Ok();
}

void Trainer::forward_backward() {
  State& s = *s_;
  const Network& net = *s.net;
  const int k = net.classes();
  const int chunks = s.chunks();
  s.pool->run(chunks, [&](size_t c, int worker) {
    const int begin = static_cast<int>(c) * s.opt.chunk_size;
    const int m = std::min(s.batch_n, begin + s.opt.chunk_size) - begin;
    const float* x = s.batch_in.data() + static_cast<size_t>(begin) * s.in_size;
    const int* labels = s.batch_labels.data() + begin;
    Activations<float>& a = s.acts[worker];
    net.forward(m, x, &a);
    s.chunk_loss[c] = net.loss(m, labels, a);
    int correct = 0;
    for (int i = 0; i < m; ++i) correct += argmax(a.probs() + static_cast<size_t>(i) * k, k) == labels[i];
    s.chunk_correct[c] = correct;
    std::vector<float>& g = s.chunk_grad[c];
    std::fill(g.begin(), g.end(), 0.0f);
    net.backward(m, x, labels, &a, g.data());
  });
  // The fixed reduction order: chunk 0, 1, 2, ... for every parameter.
  const float inv = 1.0f / static_cast<float>(s.batch_n);
  const size_t p = s.grad.size();
  std::copy(s.chunk_grad[0].begin(), s.chunk_grad[0].end(), s.grad.begin());
  for (int c = 1; c < chunks; ++c) {
    const float* g = s.chunk_grad[c].data();
    for (size_t j = 0; j < p; ++j) s.grad[j] += g[j];
  }
  for (size_t j = 0; j < p; ++j) s.grad[j] *= inv;
  double loss = 0.0;
  int correct = 0;
  for (int c = 0; c < chunks; ++c) {
    loss += s.chunk_loss[c];
    correct += s.chunk_correct[c];
  }
  s.loss = static_cast<float>(loss / s.batch_n);
  s.accuracy = static_cast<float>(correct) / static_cast<float>(s.batch_n);
}

void Trainer::update() {
  State& s = *s_;
  const TrainOptions& o = s.opt;
  const float lr = learning_rate_at(s.step);
  std::vector<float>& w = s.net->params();
  const size_t p = w.size();
  if (o.optimizer == Optimizer::kAdamW) {
    s.beta1_t *= o.beta1;
    s.beta2_t *= o.beta2;
    const float c1 = static_cast<float>(1.0 / (1.0 - s.beta1_t));
    const float c2 = static_cast<float>(1.0 / (1.0 - s.beta2_t));
    for (size_t j = s.first_trainable; j < p; ++j) {
      const float g = s.grad[j];
      s.m[j] = o.beta1 * s.m[j] + (1.0f - o.beta1) * g;
      s.v[j] = o.beta2 * s.v[j] + (1.0f - o.beta2) * g * g;
      const float step = (s.m[j] * c1) / (std::sqrt(s.v[j] * c2) + o.epsilon);
      const float decay = s.decay[j] ? o.weight_decay * w[j] : 0.0f;
      w[j] -= lr * (step + decay);
    }
  } else {
    for (size_t j = s.first_trainable; j < p; ++j) {
      const float g = s.grad[j] + (s.decay[j] ? o.weight_decay * w[j] : 0.0f);
      s.m[j] = o.momentum * s.m[j] + g;
      w[j] -= lr * s.m[j];
    }
  }
  ++s.step;
}

Result<Evaluation> Trainer::validate() {
  State& s = *s_;
  if (s.validation == nullptr || s.validation->size() == 0) {
    Evaluation e;
    e.classes = s.net->classes();
    e.confusion.assign(static_cast<size_t>(e.classes) * e.classes, 0);
    return e;
  }
  return evaluate_on(*s.pool, s.acts, *s.net, *s.validation);
}

Result<TrainHistory> Trainer::run() {
  State& s = *s_;
  const TrainOptions& o = s.opt;
  TrainHistory h;
  h.train_samples = train_size();
  h.validation_samples = validation_size();
  const auto t0 = Clock::now();
  const int batches = batches_per_epoch();
  const double total_batches = static_cast<double>(o.epochs) * batches;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    const auto te = Clock::now();
    double loss_sum = 0.0, acc_sum = 0.0;
    float lr = 0.0f;
    for (int b = 0; b < batches; ++b) {
      Status st = load_batch(epoch, b);
      if (!st.ok()) return Error{st.message()};
      forward_backward();
      lr = learning_rate_at(s.step);
      update();
      loss_sum += s.loss;
      acc_sum += s.accuracy;
      h.batch_loss.push_back(s.loss);
      h.batch_accuracy.push_back(s.accuracy);
      if (o.on_progress) {
        TrainProgress p;
        p.epoch = epoch;
        p.epochs = o.epochs;
        p.batch = b;
        p.batches = batches;
        p.loss = static_cast<float>(loss_sum / (b + 1));
        p.accuracy = static_cast<float>(acc_sum / (b + 1));
        p.learning_rate = lr;
        p.elapsed_s = seconds_since(t0);
        const double done = static_cast<double>(epoch) * batches + b + 1;
        p.remaining_s = p.elapsed_s / done * (total_batches - done);
        o.on_progress(p);
      }
    }
    auto val = validate();
    if (!val.ok()) return val.error();
    EpochStats e;
    e.epoch = epoch;
    e.train_loss = loss_sum / batches;
    e.train_accuracy = acc_sum / batches;
    e.val_loss = val->loss;
    e.val_accuracy = val->accuracy;
    e.learning_rate = lr;
    e.seconds = seconds_since(te);
    h.epochs.push_back(e);
    if (o.on_epoch) o.on_epoch(e);
    if (epoch + 1 == o.epochs) h.validation = std::move(val.value());
  }
  h.seconds = seconds_since(t0);
  return h;
}

Result<TrainHistory> train(Network* net, const Dataset& data, const TrainOptions& options) {
  auto trainer = Trainer::create(net, data, options);
  if (!trainer.ok()) return trainer.error();
  return trainer->run();
}

}  // namespace afeis::cnn
