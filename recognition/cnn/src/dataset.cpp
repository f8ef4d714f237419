// The in-memory dataset: samples packed one bit per pixel.
#include "afeis/cnn/dataset.hpp"

#include <algorithm>
#include <atomic>

#include "parallel.hpp"

namespace afeis::cnn {

InMemoryDataset::InMemoryDataset(Shape shape, std::vector<std::string> class_names)
    : shape_(shape),
      names_(std::move(class_names)),
      bytes_per_image_((static_cast<size_t>(shape.h) * shape.w + 7) / 8) {}

Status InMemoryDataset::add(const uint8_t* pixels, int label) {
  if (label < 0 || label >= static_cast<int>(names_.size()))
    return Error{"sample " + std::to_string(labels_.size()) + ": label " + std::to_string(label) +
                 " outside the " + std::to_string(names_.size()) + " classes"};
  const size_t n = static_cast<size_t>(shape_.h) * shape_.w;
  const size_t at = bits_.size();
  bits_.resize(at + bytes_per_image_, 0);
  for (size_t i = 0; i < n; ++i)
    if (pixels[i]) bits_[at + i / 8] |= static_cast<uint8_t>(1u << (i % 8));
  labels_.push_back(label);
  return Status::Ok();
}

Status InMemoryDataset::get(size_t index, uint8_t* pixels, int* label) const {
  if (index >= labels_.size())
    return Error{"sample " + std::to_string(index) + " outside the " +
                 std::to_string(labels_.size()) + " samples"};
  const size_t n = static_cast<size_t>(shape_.h) * shape_.w;
  const uint8_t* b = bits_.data() + index * bytes_per_image_;
  for (size_t i = 0; i < n; ++i) pixels[i] = (b[i / 8] >> (i % 8)) & 1u;
  *label = labels_[index];
  return Status::Ok();
}

Result<InMemoryDataset> InMemoryDataset::copy_of(const Dataset& source, int threads) {
  const Shape s = source.shape();
  if (s.c != 1) return Error{"dataset images must have 1 channel, not " + std::to_string(s.c)};
  InMemoryDataset out(s, source.class_names());
  const size_t n = source.size();
  const size_t pixels = static_cast<size_t>(s.h) * s.w;
  // Decode in blocks so that memory stays bounded; each sample has its slot.
  constexpr size_t kBlock = 4096;
  std::vector<uint8_t> block(kBlock * pixels);
  std::vector<int> labels(kBlock);
  std::vector<Status> status(kBlock);
  detail::ThreadPool pool(detail::resolve_threads(threads));
  for (size_t start = 0; start < n; start += kBlock) {
    const size_t count = std::min(kBlock, n - start);
    pool.run(count, [&](size_t i, int) {
      status[i] = source.get(start + i, block.data() + i * pixels, &labels[i]);
    });
    for (size_t i = 0; i < count; ++i) {
      if (!status[i].ok()) return Error{status[i].message()};
      Status added = out.add(block.data() + i * pixels, labels[i]);
      if (!added.ok()) return Error{added.message()};
    }
  }
  return out;
}

ConcatDataset::ConcatDataset(std::vector<const Dataset*> parts) : parts_(std::move(parts)) {
  for (const Dataset* d : parts_) total_ += d->size();
}

Result<ConcatDataset> ConcatDataset::create(std::vector<const Dataset*> parts) {
  if (parts.empty()) return Error{"no datasets to join"};
  for (size_t i = 1; i < parts.size(); ++i) {
    if (parts[i]->shape() != parts[0]->shape())
      return Error{"dataset " + std::to_string(i) + " has images " + to_string(parts[i]->shape()) +
                   ", dataset 0 " + to_string(parts[0]->shape())};
    if (parts[i]->class_names() != parts[0]->class_names())
      return Error{"dataset " + std::to_string(i) + " has other class names than dataset 0"};
  }
  return ConcatDataset(std::move(parts));
}

Status ConcatDataset::get(size_t index, uint8_t* pixels, int* label) const {
  for (const Dataset* d : parts_) {
    if (index < d->size()) return d->get(index, pixels, label);
    index -= d->size();
  }
  return Error{"sample beyond the " + std::to_string(total_) + " samples"};
}

}  // namespace afeis::cnn
