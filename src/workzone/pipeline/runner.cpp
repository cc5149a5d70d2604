#include "workzone/pipeline/runner.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "workzone/context/scene_context_stage.hpp"
#include "workzone/detect/detector_factory.hpp"
#include "workzone/detect/perception_io.hpp"
#include "workzone/io/frame_source.hpp"
#include "workzone/output/event_writer.hpp"
#include "workzone/output/overlay.hpp"
#include "workzone/output/timeline_writer.hpp"
#include "workzone/speed/speed_stage.hpp"
#include "workzone/temporal/temporal_core.hpp"
#include "workzone/verify/verifier_factory.hpp"
#include "workzone/verify/verifier_stage.hpp"

namespace workzone {
namespace fs = std::filesystem;

std::string RunSummary::one_line() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld frames (%.1f s of input) in %.2f s = %.1f fps | OUTSIDE %.1f s, APPROACHING %.1f s, "
                "INSIDE %.1f s, "
                "EXITING %.1f s | %d transitions | detector %s (preset %s), verifier %s, scene context %s",
                static_cast<long long>(frames), seconds_media, seconds_wall, fps(), seconds_in_state[0],
                seconds_in_state[1], seconds_in_state[2], seconds_in_state[3], transitions, detector.c_str(),
                preset.c_str(), verifier.c_str(), scene_context.c_str());
  std::string line = buf;
  if (speed_reading)
    line += " | speed " + speed_mode + ": " + std::to_string(speed_limits_confirmed) + " limits confirmed";
  else
    line += " | speed reading off" + (speed_warning.empty() ? std::string() : " (" + speed_warning + ")");
  return line;
}

namespace {

nlohmann::json summary_json(const RunSummary& s, const std::optional<std::string>& error) {
  nlohmann::json j = {{"input", s.input_description},
                      {"detector", s.detector},
                      {"verifier", s.verifier},
                      {"verifier_calls", s.verifier_calls},
                      {"scene_context", s.scene_context},
                      {"scene_context_changes", s.scene_context_changes},
                      {"preset", s.preset},
                      {"frames", s.frames},
                      {"seconds_wall", s.seconds_wall},
                      {"seconds_media", s.seconds_media},
                      {"fps", s.fps()},
                      {"transitions", s.transitions},
                      {"seconds_in_state",
                       {{"OUTSIDE", s.seconds_in_state[0]},
                        {"APPROACHING", s.seconds_in_state[1]},
                        {"INSIDE", s.seconds_in_state[2]},
                        {"EXITING", s.seconds_in_state[3]}}}};
  j["speed"] = {{"enabled", s.speed_reading},
                {"mode", s.speed_mode},
                {"limits_confirmed", s.speed_limits_confirmed},
                {"readings", s.speed_readings},
                {"ocr_passes", s.speed_ocr.passes},
                {"ocr_full_frame_passes", s.speed_ocr.full_passes},
                {"ocr_crops_read", s.speed_ocr.crops_read},
                {"ocr_crops_skipped", s.speed_ocr.crops_skipped},
                {"ocr_jobs_replaced", s.speed_ocr.jobs_replaced},
                {"ocr_errors", s.speed_ocr.errors},
                {"ocr_seconds", s.speed_ocr.ocr_seconds},
                {"ocr_full_frame_seconds", s.speed_ocr.full_frame_seconds}};
  if (!s.speed_warning.empty()) j["speed"]["warning"] = s.speed_warning;
  j["complete"] = !error.has_value();
  if (error) j["error"] = *error;
  return j;
}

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

/// A small JPEG of each transition frame, for `workzone report` and for eyeballing a run.
Status write_thumbnail(const fs::path& dir, const TemporalOutput& row, const cv::Mat& image) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  cv::Mat small;
  const double scale = 320.0 / std::max(1, image.cols);
  cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
  const std::string name = std::to_string(row.frame) + "_" + to_string(row.transition->from) + "-" +
                           to_string(row.transition->to) + ".jpg";
  if (!cv::imwrite((dir / name).string(), small))
    return fail((dir / name).string() + ": cannot write thumbnail");
  return {};
}

}  // namespace

Result<RunSummary> run_pipeline(const Config& requested, const RunOptions& options,
                                const ProgressCallback& progress) {
  // A replayed trace may come from any detector, so `preset: auto` means the paper's values there.
  Config config = requested;
  if (!options.replay_perception.empty()) apply_preset(config, /*replaying_perception=*/true);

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

  const fs::path out = options.out_dir;
  auto timeline = TimelineWriter::create((out / "timeline.csv").string());
  if (!timeline) return tl::unexpected(timeline.error());
  auto events = EventWriter::create((out / "events.jsonl").string());
  if (!events) return tl::unexpected(events.error());
  std::optional<PerceptionWriter> perception_out;
  if (!feed.replay || !options.save_perception.empty()) {
    const std::string path =
        options.save_perception.empty() ? (out / "perception.jsonl").string() : options.save_perception;
    auto w = PerceptionWriter::create(path);
    if (!w) return tl::unexpected(w.error());
    perception_out = std::move(*w);
  }
  {
    std::ofstream cfg(out / "config.yaml");
    cfg << config_to_yaml(config);
  }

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
      // The core's c_yolo: same cue groups and cue scoring as TemporalCore(config.temporal) below.
      verifier.emplace(std::move(*v), CueScorer(config.temporal.cue_groups, config.temporal.cue_scoring),
                       config.verifier.every_n_frames);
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

  std::optional<std::ofstream> speed_log;  // every OCR reading, for diagnosing misses
  if (speed) speed_log.emplace(out / "speed_readings.jsonl");

  TemporalCore core(config.temporal);
  std::optional<OverlayRenderer> renderer;
  std::optional<OverlayVideoWriter> video_out;
  if (options.overlay) {
    renderer.emplace(OverlayConfig{}, config.temporal.state_machine, core.scorer());
    const double fps = feed.source->info().fps > 0 ? feed.source->info().fps / options.stride : 30.0;
    video_out.emplace((out / "overlay.mp4").string(), fps);
  }

  const auto write_summary = [&](const std::optional<std::string>& error) {
    std::ofstream s(out / "summary.json");
    s << summary_json(summary, error).dump(2) << '\n';
  };
  const auto started = std::chrono::steady_clock::now();
  const auto finish = [&](const std::optional<std::string>& error) {
    summary.seconds_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    write_summary(error);
  };

  std::optional<double> first_time, last_time;
  ZoneState last_state = ZoneState::kOutside;
  while (!options.max_frames || summary.frames < *options.max_frames) {
    auto item = feed.next();
    if (!item) {
      finish(item.error().message);
      return tl::unexpected(item.error());
    }
    if (!*item) break;
    auto& [perception, image] = **item;
    // Scene context first: a context switch changes the gate and thresholds this frame already uses.
    std::optional<nlohmann::json> context_event;
    if (scene_context) {
      auto c = scene_context->step(image, core);
      if (!c) {
        const Error e{"frame " + std::to_string(perception.frame) + ": " + c.error().message};
        finish(e.message);
        return tl::unexpected(e);
      }
      summary.scene_context_changes = scene_context->changes();
      if (c->changed)
        context_event = nlohmann::json{{"type", "scene_context"},
                                       {"frame", perception.frame},
                                       {"time_sec", perception.time_sec},
                                       {"context", c->label},
                                       {"probability", c->classification->probability}};
    }
    if (verifier) {
      auto clip = verifier->step(image, perception.detections, core.fusion().clip_gate);
      if (!clip) {
        const Error e{"frame " + std::to_string(perception.frame) + ": " + clip.error().message};
        finish(e.message);
        return tl::unexpected(e);
      }
      perception.clip = *clip;  // also recorded in perception.jsonl, so a replay reproduces the run
      summary.verifier_calls = verifier->calls();
    }
    const TemporalOutput row = core.step(perception);
    if (last_time) summary.seconds_in_state[static_cast<int>(last_state)] += row.time_sec - *last_time;
    if (!first_time) first_time = row.time_sec;
    last_time = row.time_sec;
    last_state = row.state;
    if (row.transition) ++summary.transitions;

    SpeedStepOutput speed_out;
    if (speed && !image.empty()) {
      speed_out = speed->step(perception, image, row.state);
      summary.speed_limits_confirmed = speed->limits_confirmed();
      summary.speed_readings = speed->readings();
    }

    Status st = timeline->write(row, perception.detections.size(), speed_out.columns);
    if (st && context_event) st = events->write(*context_event);
    if (st && row.transition) st = events->write_transition(row);
    if (st && row.transition && !image.empty()) st = write_thumbnail(out / "thumbnails", row, image);
    for (const auto& e : speed_out.events)
      if (st) st = events->write(e);
    if (speed_log && !speed_out.readings.empty()) {
      for (const auto& r : speed_out.readings) *speed_log << r.dump() << '\n';
      speed_log->flush();
    }
    if (st && perception_out) st = perception_out->write(perception);
    if (st && renderer && !image.empty())
      st = video_out->write(renderer->render(image, perception.detections, row, speed_out.columns));
    if (!st) {
      finish(st.error().message);
      return tl::unexpected(st.error());
    }
    ++summary.frames;
    if (progress && (summary.frames % 16 == 0)) progress({summary.frames, total});
  }
  if (first_time && last_time) summary.seconds_media = *last_time - *first_time;
  if (speed) {
    // Async: readings still in the OCR worker at the end of the input are applied to the last frame.
    const SpeedStepOutput tail = speed->finish(last_state);
    Status st;
    for (const auto& e : tail.events)
      if (st) st = events->write(e);
    for (const auto& r : tail.readings) *speed_log << r.dump() << '\n';
    speed_log->flush();
    if (!st) {
      finish(st.error().message);
      return tl::unexpected(st.error());
    }
    summary.speed_limits_confirmed = speed->limits_confirmed();
    summary.speed_readings = speed->readings();
    summary.speed_ocr = speed->reader().stats();
  }
  if (video_out) {
    if (Status st = video_out->close(); !st) {
      finish(st.error().message);
      return tl::unexpected(st.error());
    }
  }
  if (progress) progress({summary.frames, summary.frames});
  finish(std::nullopt);
  if (summary.frames == 0) return fail("no frames were processed from " + summary.input_description);
  return summary;
}

}  // namespace workzone
