#include "workzone/detect/yolo_decode.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "workzone/core/types.hpp"

namespace workzone {

cv::Rect2f Letterbox::to_native(const cv::Rect2f& b, const cv::Size& native) const {
  const auto sx = [&](double v) {
    return std::clamp((v - pad_x) / scale, 0.0, static_cast<double>(native.width));
  };
  const auto sy = [&](double v) {
    return std::clamp((v - pad_y) / scale, 0.0, static_cast<double>(native.height));
  };
  const double x1 = sx(b.x), y1 = sy(b.y), x2 = sx(b.x + b.width), y2 = sy(b.y + b.height);
  return {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2 - x1),
          static_cast<float>(y2 - y1)};
}

Letterbox letterbox(const cv::Mat& bgr, const cv::Size& target, cv::Mat& out) {
  Letterbox lb;
  lb.scale =
      std::min(static_cast<double>(target.width) / bgr.cols, static_cast<double>(target.height) / bgr.rows);
  const int w = static_cast<int>(std::lround(bgr.cols * lb.scale));
  const int h = static_cast<int>(std::lround(bgr.rows * lb.scale));
  lb.pad_x = (target.width - w) / 2.0;
  lb.pad_y = (target.height - h) / 2.0;
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  const int top = static_cast<int>(std::lround(lb.pad_y - 0.1)),
            left = static_cast<int>(std::lround(lb.pad_x - 0.1));
  cv::copyMakeBorder(resized, out, top, target.height - h - top, left, target.width - w - left,
                     cv::BORDER_CONSTANT, cv::Scalar(114, 114, 114));
  lb.pad_x = left;
  lb.pad_y = top;
  return lb;
}

Result<YoloLayout> resolve_layout(const std::vector<std::int64_t>& shape, std::size_t num_classes) {
  const auto nc = static_cast<std::int64_t>(num_classes);
  std::string dims;
  for (auto d : shape) dims += (dims.empty() ? "" : ", ") + std::to_string(d);
  if (shape.size() == 3 && shape[0] == 1) {
    if (shape[1] == 4 + nc && shape[2] > 0) return YoloLayout::kChannelsFirst;
    if (shape[2] == 5 + nc && shape[1] > 0) return YoloLayout::kAnchorsFirst;
  }
  // Name only the class counts a layout can actually give (a dimension below 5 fits no YOLOv5 model).
  std::string implied;
  if (shape.size() == 3 && shape[0] == 1) {
    if (shape[1] > 4) implied = std::to_string(shape[1] - 4) + " classes in the YOLOv8/11/12 layout";
    if (shape[2] > 5) {
      implied +=
          (implied.empty() ? "" : " or ") + std::to_string(shape[2] - 5) + " classes in the YOLOv5 layout";
    }
  }
  return fail("model output shape [" + dims + "] does not match " + std::to_string(num_classes) +
              " class names: expected [1, " + std::to_string(4 + nc) + ", N] (YOLOv8/11/12) or [1, N, " +
              std::to_string(5 + nc) + "] (YOLOv5); " +
              (implied.empty() ? std::string("this shape fits neither layout") : "the model has " + implied));
}

std::vector<Detection> decode_yolo(const float* data, const std::vector<std::int64_t>& shape,
                                   YoloLayout layout, const std::vector<std::string>& names,
                                   const YoloDecodeOptions& options) {
  std::vector<Detection> out;
  const auto nc = static_cast<std::int64_t>(names.size());
  const bool channels_first = layout == YoloLayout::kChannelsFirst;
  const std::int64_t n = channels_first ? shape[2] : shape[1];
  const std::int64_t stride = channels_first ? n : 1;      // step between attributes of one anchor
  const std::int64_t row = channels_first ? 1 : shape[2];  // step between anchors
  const std::int64_t class_offset = channels_first ? 4 : 5;
  for (std::int64_t i = 0; i < n; ++i) {
    const float* a = data + i * row;
    const float objectness = channels_first ? 1.0F : a[4 * stride];
    if (objectness < options.confidence_threshold) continue;
    std::int64_t best = 0;
    float best_score = -1.0F;
    for (std::int64_t c = 0; c < nc; ++c) {
      const float s = a[(class_offset + c) * stride];
      if (s > best_score) {
        best_score = s;
        best = c;
      }
    }
    const float score = best_score * objectness;
    if (score < options.confidence_threshold) continue;
    const float cx = a[0], cy = a[stride], w = a[2 * stride], h = a[3 * stride];
    out.push_back(Detection{names[static_cast<std::size_t>(best)], std::clamp(score, 0.0F, 1.0F),
                            cv::Rect2f(cx - w / 2, cy - h / 2, w, h)});
  }
  return class_wise_nms(std::move(out), options.iou_threshold);
}

std::vector<Detection> class_wise_nms(std::vector<Detection> dets, float iou_threshold) {
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (Detection& d : dets) {
    bool suppressed = false;
    for (const Detection& k : kept) {
      if (k.class_name != d.class_name) continue;
      if (box_iou(k.box, d.box) > iou_threshold) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) kept.push_back(std::move(d));
  }
  return kept;
}

}  // namespace workzone
