// Export to Darknet cfg + weights, the format OpenCV's cv::dnn reads with
// readNetFromDarknet: an independent implementation to check ours against and
// to benchmark ours with. Our layers map one to one: conv (+ relu) →
// [convolutional] with batch_normalize=0, pad=0, padding=P; maxpool →
// [maxpool] padding=0; dense (+ relu) → [connected]; softmax → [softmax].
// Both store (C, H, W) row-major, so a [connected] after a convolution
// flattens as our dense layer does.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/network.hpp"
#include "afeis/common/result.hpp"

namespace afeis::cnn {

// The cfg text. Fails when a layer has no Darknet form (a ReLU not directly
// after a convolution or a dense layer, two ReLUs in a row).
Result<std::string> darknet_cfg(const Network& net);
// The weights file: header (major 0, minor 2, revision 0, u64 images seen 0),
// then per [convolutional] and [connected] its biases, then its weights, as
// little-endian float32.
Result<std::vector<uint8_t>> darknet_weights(const Network& net);
// Writes both files; errors name the path.
Status export_darknet(const Network& net, const std::string& cfg_path,
                      const std::string& weights_path);

}  // namespace afeis::cnn
