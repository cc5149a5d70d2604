#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "workzone/synth/synth.hpp"

namespace workzone::cli {

void add_synth_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth", "Render a synthetic drive with work zones, its ground truth and a perception trace");
  struct Options {
    std::string out;
    std::string scenario = "default";
    std::uint32_t seed = 1;
    double fps = 30.0;
    double duration = 0.0;  // 0: the preset's
    int width = 960;
    int height = 540;
    double miss = 0.1;
    double fp = 0.02;
    double jitter = 0.05;
    bool clean = false;
    bool no_video = false;
    int snapshots = 0;
    double sensor_noise = 3.0;
    int jpeg_quality = -1;                                        // -1: the preset's
    double blur = -1.0, rain = -1.0, night = -1.0, glare = -1.0;  // -1: the preset's
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out,
                  "Output directory (drive.mp4, ground_truth.json, perception.jsonl, scenario.json)")
      ->required();
  cmd->add_option("--scenario", o->scenario,
                  "Preset: default | short | no-workzone | two-zones | speed-static | speed-digital | "
                  "speed-board | speed-mixed | speed-degraded | demo")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed (layout, appearance, trace noise)")->capture_default_str();
  cmd->add_option("--fps", o->fps, "Frame rate")->capture_default_str();
  cmd->add_option("--duration", o->duration, "Clip length in seconds (default: the preset's)");
  cmd->add_option("--width", o->width, "Frame width")->capture_default_str();
  cmd->add_option("--height", o->height, "Frame height")->capture_default_str();
  cmd->add_option("--noise-miss", o->miss, "Probability of missing a visible object per frame")
      ->capture_default_str();
  cmd->add_option("--noise-fp", o->fp, "Mean false positives per frame")->capture_default_str();
  cmd->add_option("--noise-jitter", o->jitter, "Std of score noise")->capture_default_str();
  cmd->add_flag("--clean", o->clean, "No trace noise: the rendered boxes with size-based scores");
  cmd->add_flag("--no-video", o->no_video, "Write trace, ground truth and scenario only (fast)");
  cmd->add_option("--sensor-noise", o->sensor_noise, "Pixel noise std in grey levels (0 = off)")
      ->capture_default_str();
  cmd->add_option("--jpeg-quality", o->jpeg_quality,
                  "Round-trip frames through JPEG at this quality (0 = off; default: the preset's)");
  cmd->add_option("--blur", o->blur, "Extra Gaussian blur sigma in pixels (default: the preset's)");
  cmd->add_option("--rain", o->rain, "Rain streak density 0-1 (default: the preset's)");
  cmd->add_option("--night", o->night, "Night darkening 0-1 (default: the preset's)");
  cmd->add_option("--glare", o->glare, "Sun glare 0-1 (default: the preset's)");
  cmd->add_option("--snapshots", o->snapshots, "Also write every k-th frame as PNG (0 = none)");
  cmd->callback([o] {
    auto scenario = synth::scenario_preset(o->scenario, o->seed);
    if (!scenario) {
      std::cerr << "workzone: " << scenario.error().message << "\n";
      set_exit_code(2);
      return;
    }
    synth::SynthConfig config;
    config.scenario = *scenario;
    if (o->duration > 0.0) config.scenario.duration_s = o->duration;
    config.width = o->width;
    config.height = o->height;
    config.fps = o->fps;
    config.write_video = !o->no_video;
    config.snapshot_every = o->snapshots;
    config.render = synth::speed_render_preset(o->scenario, o->seed);
    if (o->scenario != "speed-degraded" || o->sensor_noise != 3.0) config.render.noise_std = o->sensor_noise;
    if (o->jpeg_quality >= 0) config.render.jpeg_quality = o->jpeg_quality;
    if (o->blur >= 0.0) config.render.blur_sigma = o->blur;
    if (o->rain >= 0.0) config.render.rain = o->rain;
    if (o->night >= 0.0) config.render.night = o->night;
    if (o->glare >= 0.0) config.render.glare = o->glare;
    config.noise.miss = o->miss;
    config.noise.false_positives = o->fp;
    config.noise.jitter = o->jitter;
    if (o->clean) config.noise = synth::NoiseConfig::none();
    auto summary = synth::run_synth(config, o->out);
    if (!summary) {
      std::cerr << "workzone: " << summary.error().message << "\n";
      set_exit_code(2);
      return;
    }
    const auto& s = *summary;
    std::printf(
        "synth: %lld frames (%s, seed %u) -> %s; OUTSIDE %lld, APPROACHING %lld, INSIDE %lld, EXITING %lld",
        static_cast<long long>(s.frames), o->scenario.c_str(), o->seed, o->out.c_str(),
        static_cast<long long>(s.frames_in_state[0]), static_cast<long long>(s.frames_in_state[1]),
        static_cast<long long>(s.frames_in_state[2]), static_cast<long long>(s.frames_in_state[3]));
    if (config.write_video && s.render_seconds > 0.0) {
      std::printf("; rendering %.0f fps, total %.1f s", static_cast<double>(s.frames) / s.render_seconds,
                  s.total_seconds);
    }
    std::printf("\n");
  });
}

}  // namespace workzone::cli
