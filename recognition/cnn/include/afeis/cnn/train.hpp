// Training and evaluation. The loop is a few verbs (llm.c style):
//
//   for each epoch:
//     for each batch:  load_batch → forward_backward → update → (progress)
//     validate         → (epoch stats)
//
// Determinism: the same seed, data and options give bit-identical weights
// whatever the thread count. A batch is cut into fixed chunks of
// `chunk_size` samples; a chunk's gradient is summed sample by sample in one
// task, and the chunk gradients are summed in chunk order; the shuffling and
// each sample's augmentation come from (seed, epoch, sample index) only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "afeis/cnn/augment.hpp"
#include "afeis/cnn/dataset.hpp"
#include "afeis/cnn/network.hpp"
#include "afeis/common/result.hpp"

namespace afeis::cnn {

namespace detail {
class ThreadPool;
}

// Results of running a network over a dataset.
struct Evaluation {
  size_t samples = 0;
  int classes = 0;
  double accuracy = 0.0;  // share of samples whose most probable class is the label
  double loss = 0.0;      // mean cross-entropy [nats]
  // classes × classes counts, row = true label, column = predicted class.
  std::vector<int64_t> confusion;
  std::vector<int> labels;         // per sample: the true label
  std::vector<int> predicted;      // per sample: the most probable class
  std::vector<float> confidence;   // per sample: its probability

  // Per class: share of that class's samples classified wrongly (0 when the
  // class has no sample).
  std::vector<double> class_error() const;
};

// Runs `net` over every sample of `data` (no augmentation) with `threads`
// threads (0: all cores). Fails when the dataset does not fit the network
// (image size, class count) or a sample cannot be read.
Result<Evaluation> evaluate(const Network& net, const Dataset& data, int threads = 0);

enum class Optimizer {
  kAdamW,        // Adam with decoupled weight decay
  kSgdMomentum,  // SGD with (heavy-ball) momentum and L2 weight decay
};

// Reported after every batch, on the thread that called run().
struct TrainProgress {
  int epoch = 0, epochs = 0;    // epoch counts from 0
  int batch = 0, batches = 0;   // batch within the epoch, counts from 0
  float loss = 0.0f;            // mean loss of this epoch's batches so far [nats]
  float accuracy = 0.0f;        // their accuracy on the augmented samples
  float learning_rate = 0.0f;
  double elapsed_s = 0.0;       // since run() started [s]
  double remaining_s = 0.0;     // estimate until the end of the last epoch [s]
};

// One line of the training curves.
struct EpochStats {
  int epoch = 0;
  double train_loss = 0.0, train_accuracy = 0.0;  // over the epoch's batches (augmented)
  double val_loss = 0.0, val_accuracy = 0.0;      // on the validation samples
  float learning_rate = 0.0f;                     // at the epoch's last batch
  double seconds = 0.0;                           // the epoch's wall time [s]
};

// What training returns: the curves and the final validation results (whose
// confusion matrix the CLI draws). Drawing is left to the CLI (OpenCV).
struct TrainHistory {
  std::vector<EpochStats> epochs;
  std::vector<float> batch_loss;      // every batch, in order [nats]
  std::vector<float> batch_accuracy;  // every batch, in order
  Evaluation validation;              // after the last epoch
  size_t train_samples = 0, validation_samples = 0;
  double seconds = 0.0;
};

struct TrainOptions {
  int epochs = 30;
  int batch_size = 64;
  int chunk_size = 8;    // samples per deterministic gradient chunk (not a thread count)
  int threads = 0;       // 0: all cores
  uint64_t seed = 1;     // shuffling, split and augmentation; init is the network's own
  Optimizer optimizer = Optimizer::kAdamW;
  float learning_rate = 3e-3f;  // peak learning rate
  float momentum = 0.9f;        // SGD
  float beta1 = 0.9f, beta2 = 0.999f, epsilon = 1e-8f;  // Adam
  float weight_decay = 1e-4f;   // weights only, never biases
  float warmup_epochs = 0.5f;   // linear warm-up from 0 to learning_rate, then
  float final_lr_fraction = 0.02f;  // cosine decay to this fraction of it
  // Share of the data held out for validation (a seeded random split), used
  // when `validation` is null. 0: no validation.
  float validation_fraction = 0.1f;
  const Dataset* validation = nullptr;  // a separate validation set (must outlive training)
  // Fine-tuning: the parameters of layers [0, frozen_layers) are not updated
  // (their gradient is still computed); 0: every layer learns.
  int frozen_layers = 0;
  AugmentOptions augment;
  std::function<void(const TrainProgress&)> on_progress;  // may be empty
  std::function<void(const EpochStats&)> on_epoch;        // may be empty
};

// A training run of a network on a dataset, verb by verb. The network and
// the datasets must outlive the Trainer.
class Trainer {
 public:
  // Fails when the options are out of range or the data do not fit the
  // network ("dataset has 3 classes, the network 50 outputs").
  static Result<Trainer> create(Network* net, const Dataset& data, const TrainOptions& options);
  Trainer(Trainer&&) noexcept;
  Trainer& operator=(Trainer&&) noexcept;
  ~Trainer();

  // The whole loop of the verbs below; the history, or the first error of a
  // sample that could not be read.
  Result<TrainHistory> run();

  // Draws the samples of batch `batch` of epoch `epoch` (the epoch's seeded
  // permutation) and augments them: (B, 1, H, W) floats and B labels.
  Status load_batch(int epoch, int batch);
  // Forward and backward over the loaded batch, chunk by chunk on the
  // threads; gradient() = mean over the batch of d(loss)/dparams.
  void forward_backward();
  // One optimizer step at the scheduled learning rate; advances the step.
  void update();
  // Evaluates the network on the validation samples (empty if none).
  Result<Evaluation> validate();

  int batches_per_epoch() const;
  // Learning rate of optimizer step `step` (warm-up, then cosine).
  float learning_rate_at(int64_t step) const;
  int64_t step() const;
  float batch_loss() const;      // mean loss of the last forward_backward [nats]
  float batch_accuracy() const;  // its accuracy
  const std::vector<float>& gradient() const;
  size_t train_size() const;
  size_t validation_size() const;

 private:
  struct State;
  explicit Trainer(std::unique_ptr<State> state);
  std::unique_ptr<State> s_;
};

// Trainer::create(net, data, options) then run(). The network should be
// initialised (Network::init) or hold weights to fine-tune.
Result<TrainHistory> train(Network* net, const Dataset& data, const TrainOptions& options);

}  // namespace afeis::cnn
