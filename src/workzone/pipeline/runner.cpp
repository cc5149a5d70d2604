#include "workzone/pipeline/runner.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "workzone/context/scene_context_stage.hpp"
#include "workzone/detect/detector_factory.hpp"
#include "workzone/detect/perception_io.hpp"
#include "workzone/io/frame_source.hpp"
#include "workzone/output/file_sinks.hpp"
#include "workzone/speed/speed_stage.hpp"
#include "workzone/temporal/temporal_core.hpp"
#include "workzone/verify/verifier_factory.hpp"
#include "workzone/verify/verifier_stage.hpp"

namespace workzone {
namespace fs = std::filesystem;

namespace {

/// Where frames and their perception come from: live detection on a source, or a replayed trace
/// (optionally aligned with the video it was recorded on, for the overlay).
class PerceptionFeed {
 public:
  std::unique_ptr<FrameSource> source;
  std::optional<PerceptionReader> replay;
  std::unique_ptr<Detector> detector;
  int stride = 1;

  /// Next processed frame (image may be empty when replaying without video); nullopt at the end.
  Result<std::optional<std::pair<FramePerception, cv::Mat>>> next() {
    using Out = std::optional<std::pair<FramePerception, cv::Mat>>;
    if (!replay) {
      auto frame = source->next();
      if (!frame) return tl::unexpected(frame.error());
      if (!*frame) return Out();
      auto dets = detector->detect((*frame)->image);
      if (!dets) return fail("frame " + std::to_string((*frame)->index) + ": " + dets.error().message);
      FramePerception p{(*frame)->index, (*frame)->time_sec, std::move(*dets), std::nullopt};
      return Out(std::in_place, std::move(p), std::move((*frame)->image));
    }
    while (true) {
      auto rec = replay->next();
      if (!rec) return tl::unexpected(rec.error());
      if (!*rec) return Out();
      FramePerception p = std::move(**rec);
      if (p.frame <= last_frame_)
        return fail(replay->path() + ": frame " + std::to_string(p.frame) +
                    " does not increase (after frame " + std::to_string(last_frame_) + ")");
      last_frame_ = p.frame;
      if (p.frame % stride != 0) continue;
      cv::Mat image;
      if (source) {
        // Advance the video to the record's frame; the video's timestamps win over the file's.
        while (true) {
          auto frame = source->next();
          if (!frame) return tl::unexpected(frame.error());
          if (!*frame)
            return fail(replay->path() + ": perception has frame " + std::to_string(p.frame) +
                        " but the video " + source->info().path + " ends before it");
          if ((*frame)->index == p.frame) {
            p.time_sec = (*frame)->time_sec;
            image = std::move((*frame)->image);
            break;
          }
        }
      }
      return Out(std::in_place, std::move(p), std::move(image));
    }
  }

 private:
  std::int64_t last_frame_ = -1;
};

}  // namespace

Result<RunSummary> run_pipeline(const Config& requested, const RunOptions& options,
                                const ProgressCallback& progress) {
  // A replayed trace may come from any detector, so `preset: auto` means the paper's values there.
  Config config = requested;
  if (!options.replay_perception.empty()) apply_preset(config, /*replaying_perception=*/true);
  // The crop verifier judges the cue detector's proposals, so the detector proposes down to its threshold.
  if (resolve_crop_verifier(config, !options.replay_perception.empty()) == kCropVerifierOnnx)
    config.cue_detector.min_score = config.crop_verifier.proposal_min_score;

  if (options.input.empty() && options.replay_perception.empty())
    return fail("nothing to run: give an input (video, folder, camera, pipeline) or --replay-perception");
  if (options.overlay && options.input.empty()) return fail("--overlay needs the video (--input) to draw on");
  if (options.stride < 1) return fail("--stride must be >= 1");
  if (options.speed_mode != "auto" && options.speed_mode != "sync" && options.speed_mode != "async" &&
      options.speed_mode != "emulate" && options.speed_mode != "off")
    return fail("speed mode must be auto, sync, async, emulate or off, got '" + options.speed_mode + "'");
  if (options.out_dir.empty()) return fail("no output directory given");
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return fail(options.out_dir + ": cannot create output directory: " + ec.message());

  RunSummary summary;
  summary.preset = config.resolved_preset;
  PerceptionFeed feed;
  feed.stride = options.stride;
  std::int64_t total = -1;
  if (!options.input.empty()) {
    SourceOptions so;
    so.stride = options.replay_perception.empty() ? options.stride : 1;
    so.folder_fps = options.folder_fps;
    auto source = open_source(options.input, so);
    if (!source) return tl::unexpected(source.error());
    feed.source = std::move(*source);
    summary.input_description = feed.source->info().description;
    const auto count = feed.source->info().frame_count;
    if (count > 0) total = (count + options.stride - 1) / options.stride;
  }
  if (!options.replay_perception.empty()) {
    auto reader = PerceptionReader::open(options.replay_perception);
    if (!reader) return tl::unexpected(reader.error());
    feed.replay = std::move(*reader);
    summary.detector = "replay:" + fs::path(options.replay_perception).filename().string();
    if (summary.input_description.empty())
      summary.input_description = "perception trace " + options.replay_perception;
  } else {
    auto detector = make_detector(config);
    if (!detector) return tl::unexpected(detector.error());
    feed.detector = std::move(*detector);
    summary.detector = feed.detector->name();
  }
  if (options.max_frames) total = total < 0 ? *options.max_frames : std::min(total, *options.max_frames);

  // One ONNX Runtime environment for every model-backed stage that runs.
  std::shared_ptr<InferenceRuntime> runtime;
  std::optional<Error> runtime_error;
  const auto shared_runtime = [&]() -> Result<std::shared_ptr<InferenceRuntime>> {
    if (!runtime && !runtime_error) {
      auto created = InferenceRuntime::create();
      if (created)
        runtime = std::move(*created);
      else
        runtime_error = created.error();
    }
    if (runtime_error) return tl::unexpected(*runtime_error);
    return runtime;
  };

  // Scene verification and scene context need pixels: a replay without the video cannot run them.
  std::optional<VerifierStage> verifier;
  const bool replaying = !options.replay_perception.empty();
  std::unique_ptr<CropVerifier> crop_verifier;
  if (resolve_crop_verifier(config, replaying) != kCropVerifierNone) {
    if (!feed.source)
      return fail(
          "crop_verifier.type onnx needs the video (--input) to verify proposals when replaying perception");
    auto rt = shared_runtime();
    if (!rt) return tl::unexpected(rt.error());
    auto cv = make_crop_verifier(config, *rt, replaying);
    if (!cv) return tl::unexpected(cv.error());
    crop_verifier = std::move(*cv);
    summary.crop_verifier = crop_verifier->name();
  }
  if (const std::string type = resolve_verifier(config, replaying); type != kVerifierNone) {
    if (!feed.source)
      return fail("verifier.type " + type +
                  " needs the video (--input) to verify frames when replaying perception");
    std::shared_ptr<InferenceRuntime> clip_runtime;  // only CLIP needs ONNX Runtime
    if (type == kVerifierClip) {
      auto rt = shared_runtime();
      if (!rt) return tl::unexpected(rt.error());
      clip_runtime = *rt;
    }
    auto v = make_verifier(config, clip_runtime, replaying);
    if (!v) return tl::unexpected(v.error());
    if (*v) {
      summary.verifier = (*v)->name();
      verifier.emplace(std::move(*v), config.verifier.every_n_frames);
    }
  }
  std::optional<SceneContextStage> scene_context;
  if (config.scene_context.enabled) {
    if (!feed.source)
      return fail(
          "scene_context.enabled needs the video (--input) to classify frames when replaying perception");
    auto rt = shared_runtime();
    if (!rt) return tl::unexpected(rt.error());
    auto classifier = make_onnx_scene_classifier(*rt, config.scene_context);
    if (!classifier) return tl::unexpected(classifier.error());
    summary.scene_context = (*classifier)->name();
    scene_context.emplace(std::move(*classifier), config.scene_context, config.temporal);
  }

  // Speed reading needs pixels and the OCR models; without either the run goes on without it.
  std::optional<SpeedStage> speed;
  if (options.speed_mode == "off" || !config.speed.enabled) {
    summary.speed_warning = "disabled by configuration";
  } else if (!feed.source) {
    summary.speed_warning = "replaying perception without video: no pixels to read";
  } else {
    const bool live = feed.source->info().live;
    const bool async = options.speed_mode == "async" || (options.speed_mode == "auto" && live);
    const SpeedReaderMode reader_mode = async                             ? SpeedReaderMode::kAsync
                                        : options.speed_mode == "emulate" ? SpeedReaderMode::kEmulated
                                                                          : SpeedReaderMode::kSync;
    auto rt = shared_runtime();
    Result<std::unique_ptr<SpeedReader>> reader =
        rt ? SpeedReader::create(*rt, config.speed, reader_mode) : tl::unexpected(rt.error());
    if (!reader) {
      summary.speed_warning = "OCR unavailable: " + reader.error().message;
    } else {
      speed.emplace(std::move(*reader), config.speed);
      summary.speed_reading = true;
      char mode[96];
      if (async)
        std::snprintf(mode, sizeof mode, "async (%.1f Hz)", config.speed.ocr_hz);
      else if (reader_mode == SpeedReaderMode::kEmulated)
        std::snprintf(mode, sizeof mode, "emulated live (%.1f Hz, %.0f ms a crop, %.0f ms a full frame)",
                      config.speed.ocr_hz, config.speed.emulated_crop_ms,
                      config.speed.emulated_full_frame_ms);
      else
        std::snprintf(mode, sizeof mode, "sync (every %d frames)", config.speed.sync_every);
      summary.speed_mode = mode;
    }
  }

  TemporalCore core(config.temporal);

  // The outputs, in the order they see each frame; summary.json last, so that it records the others'
  // errors.
  const fs::path out = options.out_dir;
  std::vector<std::unique_ptr<FrameSink>> sinks;
  const auto add = [&](auto created) -> Status {
    if (!created) return tl::unexpected(created.error());
    sinks.push_back(std::move(*created));
    return {};
  };
  if (auto st = add(TimelineSink::create((out / "timeline.csv").string())); !st)
    return tl::unexpected(st.error());
  if (auto st = add(EventsSink::create((out / "events.jsonl").string())); !st)
    return tl::unexpected(st.error());
  sinks.push_back(std::make_unique<ThumbnailSink>((out / "thumbnails").string()));
  if (speed) {
    if (auto st = add(SpeedReadingsSink::create((out / "speed_readings.jsonl").string())); !st)
      return tl::unexpected(st.error());
  }
  if (!feed.replay || !options.save_perception.empty()) {
    const std::string path =
        options.save_perception.empty() ? (out / "perception.jsonl").string() : options.save_perception;
    if (auto st = add(PerceptionSink::create(path)); !st) return tl::unexpected(st.error());
  }
  if (options.overlay) {
    const double fps = feed.source->info().fps > 0 ? feed.source->info().fps / options.stride : 30.0;
    sinks.push_back(std::make_unique<OverlaySink>((out / "overlay.mp4").string(), fps,
                                                  config.temporal.state_machine, core.scorer()));
  }
  for (const auto& make : options.extra_sinks) {
    if (auto st = add(make()); !st) return tl::unexpected(st.error());
  }
  sinks.push_back(std::make_unique<SummarySink>((out / "summary.json").string()));
  {
    std::ofstream cfg(out / "config.yaml");
    cfg << config_to_yaml(config);
  }

  const auto started = std::chrono::steady_clock::now();
  std::optional<double> first_time, last_time;
  // Finishes every sink (complete or not) and returns the first error: the run's, else a sink's.
  const auto finish = [&](std::optional<Error> error) -> Status {
    summary.seconds_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (first_time && last_time) summary.seconds_media = *last_time - *first_time;
    if (error) summary.error = error->message;
    for (auto& sink : sinks) {
      Status st = sink->finish(summary);
      if (!st && !error) {
        error = st.error();
        summary.error = error->message;
      }
    }
    if (error) return tl::unexpected(*error);
    return {};
  };
  const auto stop = [&](Error e) -> Result<RunSummary> {
    (void)finish(e);
    return tl::unexpected(std::move(e));
  };
  const auto write_all = [&](const auto& write) -> Status {
    for (auto& sink : sinks) {
      if (Status st = write(*sink); !st) return st;
    }
    return {};
  };

  ZoneState last_state = ZoneState::kOutside;
  while (!options.max_frames || summary.frames < *options.max_frames) {
    auto item = feed.next();
    if (!item) return stop(item.error());
    if (!*item) break;
    FrameResult frame;
    frame.perception = std::move((*item)->first);
    frame.image = std::move((*item)->second);
    FramePerception& perception = frame.perception;
    // The crop verifier first: every later stage sees verified detections, and perception.jsonl records
    // them, so a replay reproduces the run without the model.
    if (crop_verifier && !frame.image.empty()) {
      auto verified = crop_verifier->step(frame.image, perception.detections, perception.time_sec);
      if (!verified)
        return stop(Error{"frame " + std::to_string(perception.frame) + ": " + verified.error().message});
      perception.detections = std::move(*verified);
      summary.crop_verifier_stats = crop_verifier->stats();
    }
    // Scene context first: a context switch changes the gate and thresholds this frame already uses.
    if (scene_context) {
      auto c = scene_context->step(frame.image);
      if (!c) return stop(Error{"frame " + std::to_string(perception.frame) + ": " + c.error().message});
      if (c->parameters) core.set_parameters(c->parameters->fusion, c->parameters->state_machine);
      summary.scene_context_changes = scene_context->changes();
      if (c->changed) frame.scene_context = SceneContextChange{c->label, c->classification->probability};
    }
    if (verifier) {
      auto clip = verifier->step(frame.image, perception.detections, core.c_yolo(perception),
                                 core.fusion().clip_gate);
      if (!clip)
        return stop(Error{"frame " + std::to_string(perception.frame) + ": " + clip.error().message});
      perception.clip = *clip;  // also recorded in perception.jsonl, so a replay reproduces the run
      summary.verifier_calls = verifier->calls();
    }
    frame.temporal = core.step(perception);
    const TemporalOutput& row = frame.temporal;
    if (last_time) summary.seconds_in_state[static_cast<int>(last_state)] += row.time_sec - *last_time;
    if (!first_time) first_time = row.time_sec;
    last_time = row.time_sec;
    last_state = row.state;
    if (row.transition) ++summary.transitions;

    if (speed && !frame.image.empty()) {
      frame.speed = speed->step(perception, frame.image, row.state);
      summary.speed_limits_confirmed = speed->limits_confirmed();
      summary.speed_readings = speed->readings();
    }

    if (Status st = write_all([&](FrameSink& s) { return s.write(frame); }); !st) return stop(st.error());
    ++summary.frames;
    if (progress && (summary.frames % 16 == 0)) progress({summary.frames, total});
  }
  if (speed) {
    // Async: readings still in the OCR worker at the end of the input are applied to the last frame.
    const SpeedStepOutput tail = speed->finish(last_state);
    if (Status st = write_all([&](FrameSink& s) { return s.write_late(tail); }); !st) return stop(st.error());
    summary.speed_limits_confirmed = speed->limits_confirmed();
    summary.speed_readings = speed->readings();
    summary.speed_ocr = speed->reader().stats();
  }
  if (progress) progress({summary.frames, summary.frames});
  if (Status st = finish(std::nullopt); !st) return tl::unexpected(st.error());
  if (summary.frames == 0) return fail("no frames were processed from " + summary.input_description);
  return summary;
}

}  // namespace workzone
