#include "workzone/speed/speed_reader.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>
#include <opencv2/imgproc.hpp>

#include "workzone/core/types.hpp"
#include "workzone/speed/grey_histogram.hpp"
#include "workzone/speed/led_reconstruct.hpp"

namespace workzone {
namespace {

/// Fraction of dark pixels in a region: an LED panel is mostly unlit background. Dark is grey below 70, or
/// where a low sun's veiling glare lifts every level, less than 60 above the region's own black (its 5th
/// percentile) and below the middle of its black and white (5th and 95th). On generated glare drives an unlit
/// panel is grey 105-160 with its lit LEDs 210-250: 0.55-0.85 dark once the sign is 30 px tall; a glared
/// R2-1's numerals are 135-190 on a 245-255 face: 0.24-0.49 (70 would make both 0).
double dark_fraction(const cv::Mat& bgr) {
  if (bgr.empty()) return 0.0;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const GreyHistogram h(grey);
  const int black = h.percentile(0.05), white = h.percentile(0.95);
  const int level = std::max(70, std::min(black + 60, (black + white) / 2));
  return static_cast<double>(cv::countNonZero(grey < level)) / static_cast<double>(grey.total());
}

}  // namespace

cv::Rect crop_rect(const cv::Rect2f& box, cv::Size frame) {
  const float m = 0.08F * std::max(box.width, box.height);
  const cv::Rect r(cv::Rect2f(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

cv::Rect zoom_window(const SpeedConfig& c, cv::Size frame) {
  const double w = c.window_width * frame.width, h = c.window_height * frame.height;
  const cv::Rect r(cv::Rect2d(0.5 * (frame.width - w), c.window_top * frame.height, w, h));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

std::optional<SignKind> candidate_kind(const std::string& c) {
  if (c == "Regulatory Sign") return SignKind::kR2_1;
  if (c == "Temporary Traffic Control Message Board" || c == "Arrow Board") return SignKind::kMessageBoard;
  if (c.rfind("Temporary Traffic Control Sign", 0) == 0) return SignKind::kStaticSign;
  return std::nullopt;
}

std::vector<SpeedCandidate> speed_candidates(const std::vector<Detection>& detections, const cv::Mat& frame) {
  std::vector<SpeedCandidate> out;
  const cv::Rect2f bounds(0.0F, 0.0F, static_cast<float>(frame.cols), static_cast<float>(frame.rows));
  for (const auto& d : detections) {
    auto kind = candidate_kind(d.class_name);
    if (!kind) continue;
    const cv::Rect2f box = d.box & bounds;
    if (box.width < 2 || box.height < 2) continue;
    if (*kind == SignKind::kR2_1 && !frame.empty()) {
      // A digital speed-limit sign is a white frame with the SPEED LIMIT legend on top and an LED panel
      // below; the dark panel is what tells it from a printed R2-1.
      const cv::Rect lower(cv::Rect2f(box.x + 0.15F * box.width, box.y + 0.5F * box.height, 0.7F * box.width,
                                      0.4F * box.height));
      const cv::Rect r = lower & cv::Rect(0, 0, frame.cols, frame.rows);
      if (r.area() >= 4 && dark_fraction(frame(r)) > 0.55) *kind = SignKind::kDigitalSign;
    }
    out.push_back({box, *kind, d.coasted});
  }
  return out;
}

struct SpeedReader::Job {
  std::int64_t frame = 0;
  double time_sec = 0.0;
  struct Item {
    cv::Rect2f box;
    cv::Point origin;  // crop's top-left in the frame
    SignKind kind = SignKind::kUnknown;
    int candidate = -1;
    bool predicted = false;      // SpeedCandidate::predicted_for_track: a tracked sign's box, not a proposal
    std::vector<cv::Mat> crops;  // owned copies; several consecutive frames for LED signs
  };
  std::vector<Item> items;
  int skipped = 0;       // candidates not read (SpeedCandidate::skip_reading)
  cv::Mat full_frame;    // owned copy, only when a full-frame pass is due
  cv::Rect full_window;  // when not empty, that pass reads only this part of it (the zoom window)
  std::int64_t full_frame_index = 0;
  double full_frame_time = 0.0;
};

struct SpeedReader::Worker {
  mutable std::mutex mutex;
  std::condition_variable wake;
  std::optional<Job> pending;
  bool busy = false;
  bool stop = false;
  std::vector<SpeedReading> done;
  SpeedReaderStats stats;
  // A worker's OCR sessions are its own: the models' inference buffers are not shared across threads.
  std::unique_ptr<Ocr> ocr;
  std::unique_ptr<SignReader> reader;
  std::thread thread;
};

Result<std::unique_ptr<SpeedReader>> SpeedReader::create(std::shared_ptr<InferenceRuntime> runtime,
                                                         const SpeedConfig& config, SpeedReaderMode mode) {
  // Async: one worker reads candidates and one the full frame, each with its own models, so a 170 ms
  // full-frame pass never delays the candidates' readings.
  const int workers = mode != SpeedReaderMode::kAsync ? 1 : (config.full_frame_hz > 0.0 ? 2 : 1);
  std::vector<std::unique_ptr<Ocr>> ocrs;
  for (int i = 0; i < workers; ++i) {
    auto ocr = Ocr::load(runtime, config.ocr);
    if (!ocr) return tl::unexpected(ocr.error());
    ocrs.push_back(std::make_unique<Ocr>(std::move(*ocr)));
  }
  std::unique_ptr<SpeedReader> r(new SpeedReader(config, mode, std::move(ocrs)));
  return r;
}

SpeedReader::SpeedReader(const SpeedConfig& config, SpeedReaderMode mode,
                         std::vector<std::unique_ptr<Ocr>> ocrs)
    : config_(config), mode_(mode) {
  if (mode_ != SpeedReaderMode::kAsync) {
    ocr_ = std::move(ocrs.front());
    reader_ = std::make_unique<SignReader>(*ocr_, config_.ocr);
    return;
  }
  candidate_worker_ = start_worker(std::move(ocrs.front()), config_.ocr_hz);
  if (ocrs.size() > 1) full_worker_ = start_worker(std::move(ocrs.back()), config_.full_frame_hz);
}

std::unique_ptr<SpeedReader::Worker> SpeedReader::start_worker(std::unique_ptr<Ocr> ocr, double hz) {
  auto worker = std::make_unique<Worker>();
  worker->ocr = std::move(ocr);
  worker->reader = std::make_unique<SignReader>(*worker->ocr, config_.ocr);
  worker->thread = std::thread([&w = *worker, hz] {
    using Clock = std::chrono::steady_clock;
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / std::max(0.1, hz)));
    Clock::time_point next_start = Clock::now();
    std::unique_lock lock(w.mutex);
    while (true) {
      w.wake.wait(lock, [&] { return w.stop || w.pending.has_value(); });
      if (w.stop) break;
      if (Clock::now() < next_start) {
        // Too early for the next pass: wait, letting the caller refresh the mailbox meanwhile, so the pass
        // reads the freshest candidates rather than the ones that happened to arrive first.
        w.wake.wait_until(lock, next_start, [&] { return w.stop; });
        continue;
      }
      Job job = std::move(*w.pending);
      w.pending.reset();
      w.busy = true;
      lock.unlock();
      next_start = Clock::now() + period;
      std::vector<SpeedReading> out;
      SpeedReaderStats s;
      run_job(job, *w.reader, out, s);
      lock.lock();
      for (auto& r : out) w.done.push_back(std::move(r));
      w.stats += s;
      w.busy = false;
      w.wake.notify_all();
    }
  });
  return worker;
}

SpeedReader::~SpeedReader() {
  for (Worker* w : {candidate_worker_.get(), full_worker_.get()}) {
    if (!w) continue;
    {
      std::lock_guard lock(w->mutex);
      w->stop = true;
    }
    w->wake.notify_all();
    w->thread.join();
  }
}

bool SpeedReader::submit(std::int64_t frame, double time_sec, const cv::Mat& native,
                         const std::vector<SpeedCandidate>& candidates) {
  const std::int64_t k = sync_stats_.submitted++;
  const cv::Size size = native.size();
  if (native.empty()) return false;

  // LED history every frame (cheap: a few small crops), so a pass has consecutive frames to pool.
  std::vector<int> led_of(candidates.size(), -1);
  if (config_.led_frames > 1) {
    std::vector<bool> used(led_.size(), false);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const auto& c = candidates[i];
      if (!is_led(c.kind) || c.box.height < config_.min_candidate_px) continue;
      const cv::Rect r = crop_rect(c.box, size);
      if (r.area() <= 0) continue;
      int best = -1;
      double best_iou = 0.3;
      for (std::size_t h = 0; h < led_.size(); ++h) {
        const double v = box_iou(led_[h].box, c.box);
        if (!used[h] && v >= best_iou) best = static_cast<int>(h), best_iou = v;
      }
      if (best < 0) {
        led_.push_back({c.box, {}, frame});
        used.push_back(false);
        best = static_cast<int>(led_.size() - 1);
      }
      used[static_cast<std::size_t>(best)] = true;
      auto& h = led_[static_cast<std::size_t>(best)];
      h.box = c.box;
      h.last_frame = frame;
      h.crops.push_back(native(r).clone());
      if (h.crops.size() > static_cast<std::size_t>(config_.led_frames)) h.crops.erase(h.crops.begin());
      led_of[i] = best;
    }
    std::erase_if(led_, [&](const LedHistory& h) { return frame - h.last_frame > 10; });
    // Indices into led_ may have shifted after erase_if; rebuild by box identity.
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (led_of[i] < 0) continue;
      led_of[i] = -1;
      for (std::size_t h = 0; h < led_.size(); ++h)
        if (led_[h].last_frame == frame && led_[h].box == candidates[i].box) led_of[i] = static_cast<int>(h);
    }
  }

  bool candidates_due = true, full_due = false;
  if (mode_ == SpeedReaderMode::kSync) {
    candidates_due = k % config_.sync_every == 0;
    full_due = config_.full_frame_every > 0 && k % config_.full_frame_every == 0;
  } else if (mode_ == SpeedReaderMode::kEmulated) {
    if (emulated_last_time_ > -std::numeric_limits<double>::infinity())
      emulated_frame_interval_ = time_sec - emulated_last_time_;
    emulated_last_time_ = time_sec;
    // A live worker that gets ready reads the freshest frame it was given: this one if the next comes later.
    const auto due = [&](const EmulatedWorker& w) {
      return time_sec + emulated_frame_interval_ > w.ready + 1e-6;
    };
    candidates_due = due(emulated_candidates_);
    full_due = config_.full_frame_hz > 0.0 && due(emulated_full_);
  } else if (config_.full_frame_hz > 0.0) {
    const double now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    if (now - last_full_time_ >= 1.0 / config_.full_frame_hz) {
      full_due = true;
      last_full_time_ = now;
    }
  }
  if (!candidates_due && !full_due) return false;

  Job job;
  job.frame = frame;
  job.time_sec = time_sec;
  if (candidates_due) {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].box.height < config_.min_candidate_px) continue;
      if (candidates[i].skip_reading)
        ++job.skipped;
      else
        order.push_back(i);
    }
    // Largest first: near signs are the legible ones, and the cap drops the far, unreadable ones.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return candidates[a].box.area() > candidates[b].box.area();
    });
    if (order.size() > static_cast<std::size_t>(config_.max_candidates))
      order.resize(static_cast<std::size_t>(config_.max_candidates));
    for (std::size_t i : order) {
      const cv::Rect r = crop_rect(candidates[i].box, size);
      if (r.area() <= 0) continue;
      Job::Item item{candidates[i].box,
                     r.tl(),
                     candidates[i].kind,
                     static_cast<int>(i),
                     candidates[i].predicted_for_track >= 0,
                     {}};
      if (led_of[i] >= 0)
        item.crops = led_[static_cast<std::size_t>(led_of[i])].crops;
      else
        item.crops.push_back(native(r).clone());
      job.items.push_back(std::move(item));
    }
  }
  if (full_due) {
    if (config_.window_every > 0 && ++full_passes_posted_ % config_.window_every == 0)
      job.full_window = zoom_window(config_, native.size());
    job.full_frame = native.clone();
    job.full_frame_index = frame;
    job.full_frame_time = time_sec;
  }
  if (job.items.empty() && job.full_frame.empty()) return false;

  if (mode_ == SpeedReaderMode::kSync) {
    run_job(job, *reader_, ready_, sync_stats_);
    return full_due;
  }
  if (mode_ == SpeedReaderMode::kEmulated) {
    submit_emulated(job, time_sec);
    return full_due;
  }
  // A job still waiting for its worker is replaced: the fresher frame is the one worth reading.
  const auto post = [](Worker& w, Job posted) {
    {
      std::lock_guard lock(w.mutex);
      if (w.pending) ++w.stats.jobs_replaced;
      w.pending = std::move(posted);
    }
    w.wake.notify_all();
  };
  if (!job.full_frame.empty() && full_worker_) {
    Job full;
    full.frame = frame;
    full.time_sec = time_sec;
    full.full_frame = std::move(job.full_frame);
    full.full_window = job.full_window;
    full.full_frame_index = job.full_frame_index;
    full.full_frame_time = job.full_frame_time;
    post(*full_worker_, std::move(full));
  }
  if (!job.items.empty()) post(*candidate_worker_, std::move(job));
  return full_due;
}

void SpeedReader::submit_emulated(Job& job, double time_sec) {
  // A pass starts once its worker is ready, ends after the time its work is charged, and the worker starts
  // no new pass within a period of the last start, as SpeedReader::start_worker's loop.
  const auto run = [&](EmulatedWorker& w, Job& pass, double hz, auto cost_of) {
    const double start = std::max(time_sec, w.ready);
    const SpeedReaderStats before = sync_stats_;
    std::vector<SpeedReading> out;
    run_job(pass, *reader_, out, sync_stats_);
    const double done = start + cost_of(before);
    w.ready = std::max(done, start + 1.0 / hz);
    for (auto& r : out) in_flight_.emplace_back(done, std::move(r));
  };
  // As live, the full frame is read by a worker of its own, so its pass never delays the candidates'.
  if (!job.full_frame.empty()) {
    Job full;
    full.frame = job.frame;
    full.time_sec = job.time_sec;
    full.full_frame = std::move(job.full_frame);
    full.full_window = job.full_window;
    full.full_frame_index = job.full_frame_index;
    full.full_frame_time = job.full_frame_time;
    run(emulated_full_, full, config_.full_frame_hz,
        [&](const SpeedReaderStats&) { return config_.emulated_full_frame_ms / 1000.0; });
  }
  if (job.items.empty()) return;
  run(emulated_candidates_, job, config_.ocr_hz, [&](const SpeedReaderStats& before) {
    return static_cast<double>(sync_stats_.crops_read - before.crops_read) * config_.emulated_crop_ms /
           1000.0;
  });
}

Result<SignReading> SpeedReader::read_candidate(SignReader& reader, cv::Mat image, SignKind kind,
                                                bool strokes_if_no_value, bool strokes_if_no_layout) {
  std::optional<SignReading> layout_read;
  double scale = 1.0;
  if (is_led(kind)) {
    auto lines =
        kind == SignKind::kDigitalSign ? reader.read_digital_sign(image) : reader.read_led_board(image);
    if (!lines) return tl::unexpected(lines.error());
    // A digital sign whose layout gave no value is read as strokes too: at dusk in rain (unseen degraded
    // 797) the layout of a 53-67 px sign read "HEE E 观" where the strokes read "图 30" at 0.975. Not on
    // a pooled crop, whose retry on the newest frame alone comes first: read as strokes, blurred 796's
    // pool read "50" at 0.756 where that retry's layout read "SPEED LIMIT 30" at 0.971.
    // A proposal in which the line reader finds no LED sign at all (no dark panel with lit lines, no digital
    // sign's legend above a panel) reads as nothing: read as strokes it was rarely anything but noise, and
    // the costliest read there is. Emulated live on unseen degraded drives 791-800, 95% of the digital-sign
    // candidates were on no sign (trailers under boards, night scenery), at 150 ms a read against 60 for a
    // board; without these strokes reads the candidates took 168 s of OCR instead of 292, and the same 46
    // of 50 signs were confirmed. A box predicted from a track is still read as strokes: a track takes an
    // LED kind from one box, and a printed R2-1's predicted boxes read its value only so
    // (SpeedEndToEnd.ASignTheDetectorMissesIsReadWhereItsTrackPredictsIt).
    if (!*lines && !strokes_if_no_layout) return make_reading({}, {SignColour::kUnknown, kind, false});
    if (*lines && (kind != SignKind::kDigitalSign || (*lines)->parsed.value_mph || !strokes_if_no_value))
      return std::move(**lines);
    if (*lines) layout_read = std::move(**lines);
    // Dot-matrix glyphs are read far better as strokes: upscale, then blur by about a dot pitch. Into a
    // buffer of its own: an LED crop shares its pixels with the history the next frames are pooled from.
    scale = std::max(1.0, 128.0 / image.rows);
    cv::Mat strokes;
    cv::resize(image, strokes, cv::Size(), scale, scale, cv::INTER_CUBIC);
    cv::GaussianBlur(strokes, strokes, cv::Size(), std::max(1.0, strokes.rows / 70.0));
    image = strokes;
  }
  Result<SignReading> r = read_crop_with_panel(reader, image, kind);
  if (!r) return r;
  if (layout_read && !r->parsed.value_mph) return std::move(*layout_read);
  // Strokes pixels -> crop pixels, as a layout reading's box is.
  if (scale != 1.0) {
    const auto k = static_cast<float>(1.0 / scale);
    r->box = cv::Rect2f(r->box.x * k, r->box.y * k, r->box.width * k, r->box.height * k);
    for (auto& line : r->lines)
      for (auto& c : line.box.corners) c *= k;
  }
  return r;
}

Result<SignReading> SpeedReader::read_crop_with_panel(SignReader& reader, const cv::Mat& image,
                                                      SignKind kind) {
  Result<SignReading> r = reader.read_crop(image, kind);
  if (!r || kind != SignKind::kDigitalSign || r->parsed.value_mph) return r;
  // The LED numerals sit in the lower panel; the detector often finds only the printed legend, so the
  // panel is recognised as one line, like the numeral retry of an R2-1.
  const cv::Rect panel(cvRound(image.cols * 0.1), cvRound(image.rows * 0.52), cvRound(image.cols * 0.8),
                       cvRound(image.rows * 0.42));
  auto digits = reader.read_crop(image(panel & cv::Rect(0, 0, image.cols, image.rows)), kind);
  if (!digits || !digits->parsed.value_mph) return r;
  std::vector<TextLine> lines = r->lines;
  lines.insert(lines.end(), digits->lines.begin(), digits->lines.end());
  SignReading merged = make_reading(std::move(lines), {r->colour, kind, false});
  merged.box = r->box;
  merged.confidence = std::min(r->confidence > 0 ? r->confidence : 1.0F, digits->confidence);
  return merged;
}

void SpeedReader::run_job(Job& job, SignReader& reader, std::vector<SpeedReading>& out,
                          SpeedReaderStats& stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!job.items.empty()) ++stats.passes;
  stats.crops_skipped += job.skipped;
  for (auto& item : job.items) {
    cv::Mat image = item.crops.back();
    const bool pooled = item.crops.size() > 1;
    if (pooled) image = pool_crops(align_crops(item.crops), LedPooling::kMax);
    Result<SignReading> r =
        read_candidate(reader, std::move(image), item.kind, /*strokes_if_no_value=*/!pooled, item.predicted);
    ++stats.crops_read;
    // Pooling fills the rows PWM flicker left dark, but whatever is bright in only one frame (a rain
    // streak, a crop misplaced by a jittering box) is in the pool too: a sign whose pooled crop gives no
    // value is read again from its newest crop alone. With LedPanelConfig::face_min_fill 0.4, on dev
    // drives: digital signs 47 -> 53 of 60, on degraded drives 2 -> 8 of 30. Retrying only when the pool
    // read no text at all: 50 of 60 and 7 of 30. The retry's single frames misread more (a flickered 60 as
    // 20), which costs agreement, not precision: one mixed-drive sign lost, no wrong value.
    // A board whose pool read its SPEED LIMIT legend shows that phase, and its newest crop alone would read
    // the same: emulated live, unseen boards 741-745 and degraded 791-800 read the same 58 signs with 36
    // crops fewer (of 7308), 12 of them 1-2 frames sooner and 2 later (1 and 3 frames).
    if (pooled && r && !r->parsed.value_mph &&
        !(item.kind == SignKind::kMessageBoard && r->parsed.limit_phrase)) {
      Result<SignReading> single =
          read_candidate(reader, item.crops.back(), item.kind, /*strokes_if_no_value=*/true, item.predicted);
      ++stats.crops_read;
      // A board's newest crop that read its SPEED LIMIT legend is kept too: the legend is what makes the
      // board's value a limit. At 60-80 px a board moves 7-11 px a frame and its pool smears: paced unseen
      // 792 read "" from its pool at 76 px, where that frame's crop alone reads "COCCN LIMIT", and its value
      // 40, read twice, stayed no limit.
      if (single &&
          (single->parsed.value_mph || (item.kind == SignKind::kMessageBoard && single->parsed.limit_phrase)))
        r = std::move(single);
    }
    if (!r) {
      ++stats.errors;
      spdlog::warn("speed: OCR failed on a candidate of frame {}: {}", job.frame, r.error().message);
      continue;
    }
    SpeedReading reading;
    reading.frame = job.frame;
    reading.time_sec = job.time_sec;
    reading.box = item.box;
    reading.kind = item.kind;
    reading.candidate = item.candidate;
    reading.reading = std::move(*r);
    // Crop pixels -> frame pixels (the pooled image has the size of the middle crop, close enough).
    reading.reading.box.x += static_cast<float>(item.origin.x);
    reading.reading.box.y += static_cast<float>(item.origin.y);
    out.push_back(std::move(reading));
  }
  if (!job.full_frame.empty()) {
    ++stats.full_passes;
    const auto t_full = std::chrono::steady_clock::now();
    auto r = job.full_window.empty() ? reader.read_frame(job.full_frame)
                                     : reader.read_window(job.full_frame, job.full_window);
    if (!r) {
      ++stats.errors;
      spdlog::warn("speed: full-frame OCR failed on frame {}: {}", job.full_frame_index, r.error().message);
    } else {
      for (auto& sr : *r) {
        // A lone SPEED LIMIT phase of a message board has no value yet, but it is what makes the board's
        // value phase a limit, so it is kept.
        if (sr.parsed.cls == ReadingClass::kNone && sr.parsed.cue == ZoneCue::kNone &&
            !(sr.parsed.limit_phrase && !sr.parsed.overlay))
          continue;
        SpeedReading reading;
        reading.frame = job.full_frame_index;
        reading.time_sec = job.full_frame_time;
        reading.box = sr.box;
        reading.kind = SignKind::kUnknown;
        reading.full_frame = true;
        reading.reading = std::move(sr);
        out.push_back(std::move(reading));
      }
    }
    stats.full_frame_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_full).count();
  }
  stats.ocr_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<SpeedReading> SpeedReader::poll(double now_sec) {
  std::vector<SpeedReading> out;
  if (mode_ == SpeedReaderMode::kSync) {
    out.swap(ready_);
    return out;
  }
  if (mode_ == SpeedReaderMode::kEmulated) {
    const auto finished = std::stable_partition(in_flight_.begin(), in_flight_.end(),
                                                [&](const auto& r) { return r.first <= now_sec; });
    for (auto it = in_flight_.begin(); it != finished; ++it) out.push_back(std::move(it->second));
    in_flight_.erase(in_flight_.begin(), finished);
  }
  for (Worker* w : {candidate_worker_.get(), full_worker_.get()}) {
    if (!w) continue;
    std::lock_guard lock(w->mutex);
    for (auto& r : w->done) out.push_back(std::move(r));
    w->done.clear();
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const SpeedReading& a, const SpeedReading& b) { return a.frame < b.frame; });
  return out;
}

void SpeedReader::drain() {
  for (Worker* w : {candidate_worker_.get(), full_worker_.get()}) {
    if (!w) continue;
    std::unique_lock lock(w->mutex);
    w->wake.wait(lock, [&] { return !w->pending && !w->busy; });
  }
}

SpeedReaderStats SpeedReader::stats() const {
  SpeedReaderStats s = sync_stats_;
  for (const Worker* w : {candidate_worker_.get(), full_worker_.get()}) {
    if (!w) continue;
    std::lock_guard lock(w->mutex);
    s += w->stats;
  }
  return s;
}

}  // namespace workzone
