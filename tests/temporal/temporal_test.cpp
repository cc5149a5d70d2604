// Golden vectors for the paper's formulas and property tests for the state machine.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "workzone/temporal/temporal_core.hpp"

namespace workzone {
namespace {

TEST(CueScore, MeanOverGroupsOfBestScore) {
  CueScorer scorer{CueGroupsConfig{}};
  std::vector<Detection> dets = {{"Cone", 0.8F, {}},
                                 {"Drum", 0.9F, {}},
                                 {"Worker", 0.5F, {}},
                                 {"Temporary Traffic Control Sign: left arrow", 0.6F, {}},
                                 {"Bike Lane", 0.99F, {}}};
  // channelization 0.9, signage 0.6, equipment 0, personnel 0.5 -> 2.0 / 4
  EXPECT_NEAR(scorer.score(dets), 0.5, 1e-6);
  EXPECT_EQ(scorer.group_of("Bike Lane"), -1);
  EXPECT_EQ(scorer.group_of("Temporary Traffic Control Sign"), 1);
  EXPECT_EQ(scorer.group_of("Temporary Traffic Control Sign: flagger"), 1);
  EXPECT_EQ(scorer.group_of("Work Equipment"), 2);
  EXPECT_DOUBLE_EQ(scorer.score({}), 0.0);
}

TEST(CueScore, AllGroupsSaturated) {
  CueScorer scorer{CueGroupsConfig{}};
  std::vector<Detection> dets = {{"Barrier", 1.0F, {}},
                                 {"Arrow Board", 1.0F, {}},
                                 {"Police Vehicle", 1.0F, {}},
                                 {"Police Officer", 1.0F, {}}};
  EXPECT_DOUBLE_EQ(scorer.score(dets), 1.0);
}

TEST(CueScore, WeightedGroupsWithCrowdGain) {
  CueScoringConfig scoring{.group_weights = {{"channelization", 4.0}, {"equipment", 0.5}},
                           .crowd_gain = 0.25};
  CueScorer scorer{CueGroupsConfig{}, scoring};
  std::vector<Detection> dets = {{"Cone", 0.6F, {}},   {"Cone", 0.4F, {}},   {"Drum", 0.4F, {}},
                                 {"Worker", 0.5F, {}}, {"Worker", 0.5F, {}}, {"Arrow Board", 0.8F, {}}};
  // channelization min(1, 0.6 + 0.25 * 0.8) = 0.8, signage 0.8, equipment 0, personnel 0.5 + 0.25 * 0.5
  // = 0.625; weights 4, 1, 0.5, 1 (personnel not listed) -> (3.2 + 0.8 + 0 + 0.625) / 6.5
  EXPECT_NEAR(scorer.score(dets), 4.625 / 6.5, 1e-6);
  // Many devices saturate a group at 1, not above.
  std::vector<Detection> lined(12, Detection{"Cone", 0.9F, {}});
  EXPECT_NEAR(scorer.score(lined), 4.0 / 6.5, 1e-6);
  // crowd_gain 0 and no weights is exactly the paper's formula.
  CueScorer paper{CueGroupsConfig{}, CueScoringConfig{}};
  EXPECT_NEAR(paper.score(dets), (0.6 + 0.8 + 0.0 + 0.5) / 4.0, 1e-6);
}

TEST(Fusion, GatedBlend) {
  FusionConfig f;  // gate 0.45, weight 0.6
  EXPECT_DOUBLE_EQ(fuse_scores(0.5, 0.8, f), 0.6 * 0.5 + 0.4 * 0.8);
  EXPECT_DOUBLE_EQ(fuse_scores(0.45, 0.8, f), 0.45);  // at the gate: detector only
  EXPECT_DOUBLE_EQ(fuse_scores(0.9, std::nullopt, f), 0.9);
  EXPECT_DOUBLE_EQ(fuse_scores(0.9, 0.0, f), 0.54);
}

TEST(Ema, GoldenSequence) {
  Ema ema(0.3);
  EXPECT_DOUBLE_EQ(ema.update(1.0), 0.3);
  EXPECT_DOUBLE_EQ(ema.update(1.0), 0.3 + 0.7 * 0.3);
  EXPECT_NEAR(ema.update(0.0), 0.7 * 0.51, 1e-15);
}

struct Step {
  double s;
  ZoneState expected;
};

void run_script(ZoneStateMachine& m, const std::vector<Step>& steps, double dt) {
  double t = 0;
  for (std::size_t i = 0; i < steps.size(); ++i, t += dt) {
    m.step(steps[i].s, t);
    EXPECT_EQ(m.state(), steps[i].expected) << "step " << i << " s=" << steps[i].s;
  }
}

TEST(StateMachine, FullTraversalWithHysteresis) {
  ZoneStateMachine m{StateMachineConfig{}};
  using Z = ZoneState;
  run_script(m,
             {{0.1, Z::kOutside},
              {0.3, Z::kApproaching},
              {0.69, Z::kApproaching},
              {0.70, Z::kInside},
              {0.46, Z::kInside},  // above exit threshold: hysteresis holds INSIDE
              {0.44, Z::kExiting},
              {0.69, Z::kExiting},  // needs entry threshold to go back in
              {0.7, Z::kInside},
              {0.2, Z::kExiting},
              {0.2, Z::kExiting},
              {0.2, Z::kOutside}},  // below approach for 0.67 s at 0.5 s per step: held from step 8 to 10
             0.5);
}

TEST(StateMachine, NoJumpFromOutsideToInside) {
  ZoneStateMachine m{StateMachineConfig{}};
  m.step(1.0, 0.0);
  EXPECT_EQ(m.state(), ZoneState::kApproaching);
  m.step(1.0, 0.1);
  EXPECT_EQ(m.state(), ZoneState::kInside);
}

TEST(StateMachine, ApproachingFallsBackAfterConfirmTime) {
  StateMachineConfig c;
  ZoneStateMachine m{c};
  m.step(0.4, 0.0);
  ASSERT_EQ(m.state(), ZoneState::kApproaching);
  m.step(0.1, 1.0);  // first low frame
  EXPECT_EQ(m.state(), ZoneState::kApproaching);
  m.step(0.1, 1.6);
  EXPECT_EQ(m.state(), ZoneState::kApproaching);
  m.step(0.35, 1.65);  // run broken
  m.step(0.1, 1.7);
  m.step(0.1, 2.36);
  EXPECT_EQ(m.state(), ZoneState::kApproaching);  // 0.66 s < 0.67 s
  auto tr = m.step(0.1, 2.37);
  EXPECT_EQ(m.state(), ZoneState::kOutside);
  ASSERT_TRUE(tr);
  EXPECT_STREQ(tr->reason, "score < approach_threshold for outside_confirm_s");
}

TEST(StateMachine, TimeoutDisarmsReentryUntilEvidenceDrops) {
  StateMachineConfig c;
  c.approach_timeout_s = 5.0;
  ZoneStateMachine m{c};
  m.step(0.5, 0.0);
  ASSERT_EQ(m.state(), ZoneState::kApproaching);
  m.step(0.5, 4.9);
  EXPECT_EQ(m.state(), ZoneState::kApproaching);
  auto tr = m.step(0.5, 5.0);
  ASSERT_TRUE(tr);
  EXPECT_STREQ(tr->reason, "approach_timeout_s elapsed");
  EXPECT_EQ(m.state(), ZoneState::kOutside);
  for (double t = 5.1; t < 20; t += 0.1) {
    m.step(0.5, t);  // weak but persistent evidence: stays OUTSIDE, no flicker
    ASSERT_EQ(m.state(), ZoneState::kOutside) << t;
  }
  m.step(0.2, 20.0);  // evidence drops once: re-armed
  EXPECT_EQ(m.state(), ZoneState::kOutside);
  m.step(0.5, 20.1);
  EXPECT_EQ(m.state(), ZoneState::kApproaching);
}

TEST(StateMachine, ExitingEnteredBelowApproachCountsFromEntry) {
  ZoneStateMachine m{StateMachineConfig{}};
  m.step(0.5, 0.0);
  m.step(0.9, 0.1);
  ASSERT_EQ(m.state(), ZoneState::kInside);
  m.step(0.1, 1.0);  // drops straight below approach: EXITING, and the low run starts now
  ASSERT_EQ(m.state(), ZoneState::kExiting);
  m.step(0.1, 1.66);
  EXPECT_EQ(m.state(), ZoneState::kExiting);
  m.step(0.1, 1.67);
  EXPECT_EQ(m.state(), ZoneState::kOutside);
}

bool allowed(ZoneState from, ZoneState to) {
  using Z = ZoneState;
  return (from == Z::kOutside && to == Z::kApproaching) || (from == Z::kApproaching && to == Z::kInside) ||
         (from == Z::kApproaching && to == Z::kOutside) || (from == Z::kInside && to == Z::kExiting) ||
         (from == Z::kExiting && to == Z::kInside) || (from == Z::kExiting && to == Z::kOutside);
}

/// A random but temporally correlated score stream: a random walk with occasional jumps.
std::vector<double> random_stream(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> s(static_cast<std::size_t>(n));
  double v = u(rng);
  for (auto& x : s) {
    v = u(rng) < 0.05 ? u(rng) : std::clamp(v + (u(rng) - 0.5) * 0.2, 0.0, 1.0);
    x = v;
  }
  return s;
}

TEST(StateMachineProperty, EveryTransitionFollowsTheRules) {
  std::mt19937 rng(12345);
  StateMachineConfig c;
  c.approach_timeout_s = 3.0;
  int transitions = 0;
  for (int trial = 0; trial < 200; ++trial) {
    ZoneStateMachine m{c};
    const auto stream = random_stream(rng, 600);
    const double dt = 1.0 / 30.0;
    double below_start = -1;
    for (std::size_t i = 0; i < stream.size(); ++i) {
      const double t = static_cast<double>(i) * dt;
      const double s = stream[i];
      const ZoneState before = m.state();
      const double entered = m.state_entered_sec();
      if (s < c.approach_threshold) {
        if (below_start < 0) below_start = std::max(t, 0.0);
      } else {
        below_start = -1;
      }
      const double held_from = std::max(below_start, entered);
      auto tr = m.step(s, t);
      if (!tr) {
        ASSERT_EQ(m.state(), before);
        continue;
      }
      ++transitions;
      ASSERT_TRUE(allowed(tr->from, tr->to)) << to_string(tr->from) << "->" << to_string(tr->to);
      ASSERT_EQ(tr->from, before);
      if (tr->to == ZoneState::kInside) {
        ASSERT_GE(s, c.entry_threshold);
      }
      if (tr->to == ZoneState::kApproaching) {
        ASSERT_GE(s, c.approach_threshold);
      }
      if (tr->to == ZoneState::kExiting) {
        ASSERT_LT(s, c.exit_threshold);
      }
      if (tr->to == ZoneState::kOutside) {
        const bool confirmed = below_start >= 0 && t - held_from >= c.outside_confirm_s - 1e-12;
        const bool timeout = before == ZoneState::kApproaching && t - entered >= c.approach_timeout_s - 1e-12;
        ASSERT_TRUE(confirmed || timeout) << "t=" << t;
      }
    }
  }
  EXPECT_GT(transitions, 1000);  // the streams really exercise the machine
}

/// Transition times for a continuous score curve sampled at `fps`.
std::vector<std::pair<double, ZoneState>> transitions_at(double fps,
                                                         const std::function<double(double)>& curve,
                                                         double duration) {
  ZoneStateMachine m{StateMachineConfig{}};
  std::vector<std::pair<double, ZoneState>> out;
  // Both rates sample exactly [0, duration], so the last frames do not differ by construction.
  for (int i = 0; i / fps <= duration + 1e-9; ++i) {
    const double t = i / fps;
    if (auto tr = m.step(curve(t), t)) out.emplace_back(t, tr->to);
  }
  return out;
}

TEST(StateMachineProperty, SameBehaviourAt15And30Fps) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Plateaus of 1-5 s joined by 0.5 s ramps: the shape of smoothed evidence along a drive. Every feature
    // lasts longer than a 15 fps frame, which is what "the same curve" can promise at both rates.
    std::vector<std::pair<double, double>> knots = {{0.0, u(rng) * 0.2}};
    while (knots.back().first < 120) {
      const double level = knots.back().second;
      const double hold = 1.0 + 4.0 * u(rng);
      knots.emplace_back(knots.back().first + hold, level);
      knots.emplace_back(knots.back().first + 0.5, u(rng));
    }
    auto curve = [&](double t) {
      for (std::size_t k = 1; k < knots.size(); ++k) {
        if (t <= knots[k].first) {
          const auto [t0, v0] = knots[k - 1];
          const auto [t1, v1] = knots[k];
          return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
        }
      }
      return knots.back().second;
    };
    // A low run whose length is within a frame of outside_confirm_s is a knife edge: one more sample decides
    // whether the machine falls back to OUTSIDE, at any rate. Such curves are not "the same" at 15 fps.
    bool knife_edge = false;
    double run_start = -1;
    for (int i = 0; i <= 120000 && !knife_edge; ++i) {
      const double t = i / 1000.0;
      if (curve(t) < 0.30) {
        if (run_start < 0) run_start = t;
      } else if (run_start >= 0) {
        knife_edge = std::abs((t - run_start) - 0.67) < 0.15;
        run_start = -1;
      }
    }
    if (knife_edge) continue;
    const auto t15 = transitions_at(15, curve, 120);
    const auto t30 = transitions_at(30, curve, 120);
    ASSERT_EQ(t15.size(), t30.size()) << "trial " << trial;
    for (std::size_t i = 0; i < t15.size(); ++i) {
      EXPECT_EQ(t15[i].second, t30[i].second);
      EXPECT_LE(std::abs(t15[i].first - t30[i].first), 1.0 / 15.0 + 1e-9)
          << "trial " << trial << " transition " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 500);
}

TEST(TemporalCore, ComposesStages) {
  TemporalCore core{TemporalConfig{}};
  FramePerception p{0, 0.0, {{"Cone", 1.0F, {}}, {"Worker", 1.0F, {}}}, 0.9};
  const auto out = core.step(p);
  EXPECT_DOUBLE_EQ(out.c_yolo, 0.5);
  EXPECT_DOUBLE_EQ(out.c_fused, 0.6 * 0.5 + 0.4 * 0.9);
  EXPECT_DOUBLE_EQ(out.c_ema, 0.3 * out.c_fused);
  EXPECT_EQ(out.state, ZoneState::kOutside);  // 0.198 < 0.30
}

}  // namespace
}  // namespace workzone
