#pragma once
// Configuration of the speed-limit stage as a whole (YAML section `speed`): when and where OCR runs, plus
// the OCR models and the temporal confirmation rules.
#include <type_traits>

#include "workzone/speed/ocr_config.hpp"
#include "workzone/speed/speed_config.hpp"

namespace workzone {

struct SpeedConfig {
  // Off skips loading the OCR models entirely (timeline speed columns stay empty).
  bool enabled = true;
  // Live sources: the candidate worker starts a pass at most this often, each on the freshest frame's
  // candidates (largest first, up to max_candidates). A pass takes 46 ms beside the frame loop and the
  // full-frame worker on the 2-core machine of stops 22-23, so at 5 Hz the worker idled: paced unseen drives
  // (seeds 741-745 and 791-800, 130 signs) confirmed 86 signs at 5 Hz and 93-97 in three runs at 10 Hz (5-9
  // passes/s), dev drives 33 and 37, no wrong value, 30 fps held. On stop 21's slower machine (~300 ms a
  // pass) both rates ran the worker flat out (4.3 and 6.3 passes/s; dev 36 and 33 signs, within run-to-run
  // noise): a cap the machine cannot reach costs nothing, as the frame loop never waits for the worker.
  double ocr_hz = 10.0;
  // The full-frame text-detection pass, for signs no detector proposed (what it finds becomes a tracked
  // region, read with the candidates from then on). ~170 ms alone at det_max_side 960. A sign is legible
  // for 1-2 s at 65 mph and a region needs 15 frames of track to confirm, so a pass must find a sign early:
  // in low-sun glare no proposal finds signs until they are large, and the pass is what finds them.
  // Live sources run it on a worker of its own at full_frame_hz: on the paced dev drives above, 1 Hz
  // confirmed 36 of 51 signs and 2 Hz 32, the candidates' readings being what the cores run short of; with
  // more cores, raise it. Replays use full_frame_every instead: dev degraded seeds 11-25, sync, every 30th
  // frame read 40 of 75 signs (glare 1 of 20), every 10th 44 (glare 3). The price, replaying a file alone on
  // this 2-core machine: 40.8 -> 29.4 fps on a clear drive (speed-static seed 11), 74.5 -> 45.8 on a glare
  // drive. For batch throughput over recall in glare, set full_frame_every: 30.
  double full_frame_hz = 1.0;
  // Replay/offline runs are synchronous and deterministic: candidates are read on every k-th processed
  // frame (30 fps / 3 = 10 readings per second of media) and the full frame every full_frame_every-th.
  int sync_every = 3;
  int full_frame_every = 10;  // 0 = never; 10 = 3 times per second of 30 fps media
  // Every window_every-th full-frame pass reads only the middle of the frame, around the road ahead where a
  // sign is while it is still small, upscaled to the detector's side (2x for a 960 px frame): a 25-40 px
  // sign's legend lines are 3-5 px tall, under what the detector finds at the whole frame's scale, and at
  // 2x it finds them. In low-sun glare no proposal finds a sign that small (its face joins the sky), and
  // the whole frame's pass first found unseen degraded 811's R2-1 25 at 83 px, 5 frames before it left
  // view; the window's pass reads its 25 at 32 px. Sync, the glare drives (unseen 811/815/816, dev
  // 12/18/20) read 4 -> 9 of 30 signs, and the 30 unseen drives of stops 21-32 119/130 either way. The price
  // is the whole frame read half as often: boards, whose SPEED LIMIT phase that pass often finds, lost 2
  // and gained 1 on 37 drives without glare, and a board's dot matrix upscaled 2x reads as nothing. Every
  // pass the window (1) read 11/30 glare signs; where boards matter more than low sun, 0. 0 = never.
  int window_every = 2;
  // The window, as fractions of the frame: centred, window_width wide, from window_top down window_height
  // (clipped to the frame). On the generated drives a sign 20-50 px tall is within x 0.55-0.72, y 0.27-0.42.
  double window_width = 0.5;
  double window_top = 0.15;
  double window_height = 0.45;
  // `--speed-mode emulate` replays a file with the live timing (passes at ocr_hz and full_frame_hz, each
  // reading delivered when the worker would have finished it), reading inline so the result does not depend
  // on the machine's load: live A/B comparisons without the 2-4 signs that single paced runs vary by. A pass
  // is charged this much per crop read and per full-frame pass: the means of two paced runs of the unseen
  // degraded drives 791-800 on this 2-core machine (stop 30: 31-53 ms a crop, 208-277 ms a full frame). For
  // another machine, take them from a paced run's summary.json: (ocr_seconds - ocr_full_frame_seconds) /
  // ocr_crops_read and ocr_full_frame_seconds / ocr_full_frame_passes.
  double emulated_crop_ms = 40.0;
  double emulated_full_frame_ms = 240.0;
  // Candidates whose box is shorter than this (native pixels) are not read: below ~22 px the numeral of an
  // R2-1 is under 9 px tall and misreads (30 -> 50) arrive early enough to confirm a wrong value (measured
  // on generated drives at 16 px: one wrong limit in 8 signs).
  double min_candidate_px = 22.0;
  int max_candidates = 6;  // per pass, largest first: bounds the cost of a pass on busy frames
  // Live sources: a candidate whose track read no text at all on its last live_skip_after_empty_reads
  // readings is not read again until its box has grown (or shrunk) by live_reread_growth since (its pixels
  // are what they were), nor is a sign whose value is confirmed. On paced dev drives (static, digital,
  // boards, degraded, seeds 11-13) 93% of the candidate crops were of boxes on no legible speed sign, most
  // reading nothing. This leaves out 18% of the crops on paced unseen drives (ocr_crops_skipped in
  // summary.json): most false boxes are tracked for only 1-2 readings. A box taller than its sign can delay
  // the sign's next reading (dev digital seed 12: a 39 px box on a 22 px sign). Replays read every candidate
  // every sync_every-th frame as before (0 = the same live). Lit lines on a message board count as text even
  // when they read as noise: a board's phases change what its crops show (sign_tracker.cpp).
  int live_skip_after_empty_reads = 2;
  double live_reread_growth = 1.25;
  // LED boards and digital signs: this many consecutive crops are aligned and max-pooled before OCR
  // (max measured best on banded sequences: 7/20 exact vs 0/20 for the median). 1 = no reconstruction.
  // On generated drives (dev seeds 11-15) 2 frames read 10/20 digital signs, 1 frame 9/20 and 4 frames 7/20:
  // an approached sign grows ~5% per frame, so pooling more frames smears the legend (translation-only
  // alignment); 2 still fills the rows PWM flicker leaves dark in about a third of the frames.
  int led_frames = 2;
  // Propose dark LED panels with lit dots as message boards when no detector did (led_panels.hpp).
  bool led_panels = true;
  // Propose white rectangles with text that no detector proposed (R2-1s 16-150 px tall: small ones by day,
  // any at night) as signs of unknown type (white_signs.hpp).
  bool white_signs = true;
  // A tracked sign that no proposal covers in this frame is read where its motion puts it, for up to this
  // many frames after its last box (at most two such boxes a frame; 0 = off), once its track has read the
  // sign's text (SignTracker::predictions). Live, 44-46% of the candidate passes made while a regulatory
  // sign was legible did not include it, and in 448 of 455 of them the cue detector had no box on the sign
  // in that frame (paced unseen drives of stop 27). The box never moves the track; its reading counts for
  // the track, and counts the frame when it saw the sign's text. Sync replays of the 30 unseen drives: 114
  // of 130 signs against 112 at 0, 13 confirmed sooner, 0.9% more crops, none wrong. Paced, one run each:
  // 59% of the passes made while a sign was legible read it against 56%, and 70 of 90 signs against 73
  // (single paced runs vary by 2-4), so live it is not shown to gain.
  int predict_missed_frames = 5;
  OcrConfig ocr;
  SpeedConfirmConfig confirm;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, SpeedConfig> {
  v.flag("enabled", c.enabled,
         "Read speed-limit signs; off loads no OCR model and leaves the speed columns empty");
  v.number("ocr_hz", c.ocr_hz, 0.1, 60.0, "Live sources: candidate-reading passes per second, at most");
  v.number("full_frame_hz", c.full_frame_hz, 0.0, 10.0,
           "Live sources: full-frame text-detection passes per second (finds signs no detector proposed)");
  v.integer("sync_every", c.sync_every, 1, 1000,
            "Files and replays: candidates are read on every n-th processed frame");
  v.integer("full_frame_every", c.full_frame_every, 0, 100000,
            "Files and replays: the whole frame is read every n-th processed frame; 0 = never");
  v.integer(
      "window_every", c.window_every, 0, 1000,
      "Every n-th full-frame pass reads only the frame's middle, upscaled, where small signs are; 0 = never");
  v.number("window_width", c.window_width, 0.05, 1.0,
           "That window's width as a fraction of the frame width (centred)");
  v.number("window_top", c.window_top, 0.0, 0.95, "That window's top as a fraction of the frame height");
  v.number("window_height", c.window_height, 0.05, 1.0,
           "That window's height as a fraction of the frame height");
  v.number("emulated_crop_ms", c.emulated_crop_ms, 0.1, 10000.0,
           "--speed-mode emulate: milliseconds charged per crop read, as a live worker takes");
  v.number("emulated_full_frame_ms", c.emulated_full_frame_ms, 0.1, 10000.0,
           "--speed-mode emulate: milliseconds charged per full-frame pass");
  v.number("min_candidate_px", c.min_candidate_px, 0.0, 1000.0,
           "Candidate boxes shorter than this (native pixels) are not read");
  v.integer("max_candidates", c.max_candidates, 1, 64, "Candidates read per pass at most, largest first");
  v.integer(
      "live_skip_after_empty_reads", c.live_skip_after_empty_reads, 0, 100,
      "Live: a box whose last n readings found no text is not read again until its size changes; 0 = off");
  v.number("live_reread_growth", c.live_reread_growth, 1.0, 10.0,
           "Live: the size ratio at which such a box is read again");
  v.integer("led_frames", c.led_frames, 1, 16,
            "LED boards and digital signs: consecutive crops aligned and max-pooled before OCR; 1 = none");
  v.flag("led_panels", c.led_panels,
         "Propose dark LED panels with lit dots as message boards when no detector did");
  v.flag("white_signs", c.white_signs,
         "Propose white rectangles with text that no detector proposed, as signs of unknown type");
  v.integer("predict_missed_frames", c.predict_missed_frames, 0, 30,
            "A tracked sign no proposal covers is read where its motion puts it, up to n frames; 0 = off");
  v.section(
      "ocr", [&](auto& s) { visit_fields(s, c.ocr); }, "The PP-OCRv4 models and how they run");
  v.section(
      "confirm", [&](auto& s) { visit_fields(s, c.confirm); },
      "When readings of a sign become the reported limit");
}

}  // namespace workzone
