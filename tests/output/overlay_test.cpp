#include "workzone/output/overlay.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/temporal/cue_score.hpp"

namespace workzone {
namespace {

namespace fs = std::filesystem;

CueScorer default_scorer() { return CueScorer(CueGroupsConfig{}); }

// A busy frame: every group present, boxes crowded near the banner, the sign column and the plot, plus
// the OCR's regulatory-sign proposals (which count toward nothing).
std::vector<Detection> crowded(cv::Size frame) {
  const float W = static_cast<float>(frame.width);
  const float H = static_cast<float>(frame.height);
  std::vector<Detection> d;
  const char* classes[] = {
      "Cone", "Drum", "Temporary Traffic Control Sign", "Work Vehicle", "Worker", "Arrow Board", "Barricade"};
  for (int i = 0; i < 28; ++i) {
    const float x = W * (0.02F + 0.033F * static_cast<float>(i));
    const float y = H * (i % 2 ? 0.45F : 0.05F + 0.03F * static_cast<float>(i % 7));
    d.push_back(
        {classes[i % 7], 0.3F + 0.02F * static_cast<float>(i), cv::Rect2f(x, y, W * 0.05F, H * 0.08F)});
  }
  d.push_back({"Regulatory Sign", 0.9F, cv::Rect2f(W * 0.6F, H * 0.3F, W * 0.04F, H * 0.06F)});
  d.push_back({"Regulatory Sign", 0.8F, cv::Rect2f(W * 0.7F, H * 0.3F, W * 0.04F, H * 0.06F)});
  d.push_back({"Cone", 0.95F, cv::Rect2f(W * 0.1F, H * 0.9F, W * 0.05F, H * 0.09F)});  // on the plot
  return d;
}

TemporalOutput inside_row() {
  TemporalOutput row;
  row.frame = 1234;
  row.time_sec = 1234.5;
  row.state = ZoneState::kApproaching;  // the longest state name
  row.c_yolo = 0.812;
  row.c_ema = 0.555;
  return row;
}

SpeedColumns full_speed() {
  SpeedColumns s;
  s.speed_limit_mph = 45;
  s.pending_limit_mph = 55;
  s.advisory_mph = 35;
  s.conditional = "25 workers_present";
  return s;
}

bool inside(const cv::Rect& r, const cv::Rect& outer) { return (r & outer) == r; }

class OverlayLayoutSizes : public ::testing::TestWithParam<cv::Size> {};

TEST_P(OverlayLayoutSizes, TextsNeverOverlapAndStayInTheFrame) {
  const cv::Size size = GetParam();
  const CueScorer scorer = default_scorer();
  const OverlayConfig config;
  const OverlayLayout l = layout_overlay(size, crowded(size), inside_row(), full_speed(), scorer, config);
  const cv::Rect frame(0, 0, size.width, size.height);
  ASSERT_FALSE(l.texts.empty());
  for (std::size_t i = 0; i < l.texts.size(); ++i) {
    EXPECT_TRUE(inside(l.texts[i].box, frame)) << l.texts[i].text << " at " << size;
    for (std::size_t j = i + 1; j < l.texts.size(); ++j)
      EXPECT_EQ((l.texts[i].box & l.texts[j].box).area(), 0)
          << "'" << l.texts[i].text << "' and '" << l.texts[j].text << "' overlap at " << size;
  }
  // The state is always shown, in the banner; the limit's number in the sign, which the banner never covers.
  const auto has = [&](const std::string& s, OverlayText::Role role) {
    return std::any_of(l.texts.begin(), l.texts.end(),
                       [&](const OverlayText& t) { return t.text == s && t.role == role; });
  };
  EXPECT_TRUE(has("APPROACHING", OverlayText::Role::kState)) << size;
  EXPECT_TRUE(has("45", OverlayText::Role::kSign)) << size;
  EXPECT_TRUE(has("SPEED", OverlayText::Role::kSign)) << size;
  EXPECT_TRUE(has("LIMIT", OverlayText::Role::kSign)) << size;
  ASSERT_FALSE(l.sign_column.empty());
  EXPECT_EQ((l.sign_column & l.banner).area(), 0) << size;
  EXPECT_EQ((l.sign_column & l.plot).area(), 0) << size;
  EXPECT_TRUE(inside(l.sign_column, frame)) << size;
  // Large: at least a fifth of the frame height (or the minimum size on small frames).
  EXPECT_GE(l.sign_column.height, std::min(config.min_sign_px, size.height / 5)) << size;
  // Texts sit on their own panel: state and scores in the banner, the sign's legend in the sign column,
  // the legend in the plot, labels on none of them.
  for (const OverlayText& t : l.texts) {
    switch (t.role) {
      case OverlayText::Role::kState:
      case OverlayText::Role::kScores:
        EXPECT_TRUE(inside(t.box, l.banner)) << t.text << " at " << size;
        break;
      case OverlayText::Role::kSign:
      case OverlayText::Role::kPlaque:
        EXPECT_TRUE(inside(t.box, l.sign_column)) << t.text << " at " << size;
        break;
      case OverlayText::Role::kLegend:
        EXPECT_TRUE(inside(t.box, l.plot)) << t.text << " at " << size;
        break;
      case OverlayText::Role::kLabel:
        EXPECT_EQ((t.box & l.banner).area(), 0) << t.text << " at " << size;
        EXPECT_EQ((t.box & l.sign_column).area(), 0) << t.text << " at " << size;
        EXPECT_EQ((t.box & l.plot).area(), 0) << t.text << " at " << size;
        break;
    }
  }
}

TEST_P(OverlayLayoutSizes, RendersAtThisSize) {
  // WORKZONE_OVERLAY_PNG_DIR=DIR writes the rendered frames there, to look at.
  const cv::Size size = GetParam();
  const CueScorer scorer = default_scorer();
  OverlayRenderer r({}, StateMachineConfig{}, scorer);
  cv::Mat frame(size, CV_8UC3, cv::Scalar(90, 110, 100));
  cv::rectangle(frame, cv::Rect(0, size.height / 2, size.width, size.height / 2), cv::Scalar(70, 70, 70),
                cv::FILLED);
  TemporalOutput row = inside_row();
  cv::Mat out;
  for (int i = 0; i < 30; ++i) {
    row.time_sec += 0.1;
    row.c_yolo = 0.5 + 0.4 * std::sin(i * 0.5);
    row.c_ema = 0.3 + 0.01 * i;
    out = r.render(frame, crowded(size), row, full_speed());
  }
  ASSERT_EQ(out.size(), size);
  if (const char* dir = std::getenv("WORKZONE_OVERLAY_PNG_DIR"))
    cv::imwrite(std::string(dir) + "/overlay_" + std::to_string(size.width) + "x" +
                    std::to_string(size.height) + ".png",
                out);
}

TEST_P(OverlayLayoutSizes, DrawnPixelsStayInsideTheirTextBoxes) {
  // The layout's boxes are what the overlap check relies on: every pixel a text draws must be inside its box.
  const cv::Size size = GetParam();
  const CueScorer scorer = default_scorer();
  const OverlayLayout full = layout_overlay(size, crowded(size), inside_row(), full_speed(), scorer, {});
  for (const OverlayText& t : full.texts) {
    cv::Mat canvas(size, CV_8UC3, cv::Scalar(0, 0, 0));
    OverlayLayout one;
    OverlayText white = t;
    white.colour = cv::Scalar(255, 255, 255);
    white.background.reset();
    one.texts.push_back(white);
    draw_layout(canvas, one);
    cv::Mat grey;
    cv::cvtColor(canvas, grey, cv::COLOR_BGR2GRAY);
    const int all = cv::countNonZero(grey);
    EXPECT_GT(all, 0) << t.text;
    const int in_box = cv::countNonZero(grey(t.box & cv::Rect(0, 0, size.width, size.height)));
    EXPECT_EQ(in_box, all) << "'" << t.text << "' draws " << cv::boundingRect(grey) << " outside its box "
                           << t.box << " at " << size;
  }
}

INSTANTIATE_TEST_SUITE_P(FrameSizes, OverlayLayoutSizes,
                         ::testing::Values(cv::Size(320, 180), cv::Size(426, 240), cv::Size(640, 360),
                                           cv::Size(722, 406), cv::Size(960, 540), cv::Size(1280, 720),
                                           cv::Size(1920, 1080), cv::Size(360, 640), cv::Size(1600, 300)));

TEST(OverlayLayout, BoxesOnlyForDetectionsThatCountAndOneLabelPerGroup) {
  const cv::Size size(960, 540);
  const CueScorer scorer = default_scorer();
  std::vector<Detection> d = {{"Cone", 0.6F, cv::Rect2f(300, 300, 20, 30)},
                              {"Cone", 0.9F, cv::Rect2f(400, 300, 20, 30)},
                              {"Drum", 0.7F, cv::Rect2f(500, 300, 20, 30)},
                              {"Worker", 0.5F, cv::Rect2f(600, 300, 20, 40)},
                              {"Regulatory Sign", 0.99F, cv::Rect2f(700, 200, 30, 40)},
                              {"Nonsense", 0.99F, cv::Rect2f(800, 200, 30, 40)},
                              {"Drum", 0.0F, cv::Rect2f(850, 300, 20, 30)}};
  const OverlayLayout l = layout_overlay(size, d, inside_row(), {}, scorer, {});
  // The sign proposal, the unknown class and the zero-score drum count toward nothing.
  EXPECT_EQ(l.boxes.size(), 4U);
  std::vector<std::string> labels;
  for (const OverlayText& t : l.texts)
    if (t.role == OverlayText::Role::kLabel) labels.push_back(t.text);
  // Channelization: the best (the 0.9 cone) with the two others counted; personnel: the worker.
  ASSERT_EQ(labels.size(), 2U);
  EXPECT_EQ(labels[0], "Cone 0.90 +2");
  EXPECT_EQ(labels[1], "Worker 0.50");
  EXPECT_TRUE(l.sign_column.empty());  // no speed information: no sign

  OverlayConfig one_label;
  one_label.max_labels = 1;
  const OverlayLayout l1 = layout_overlay(size, d, inside_row(), {}, scorer, one_label);
  EXPECT_EQ(std::count_if(l1.texts.begin(), l1.texts.end(),
                          [](const OverlayText& t) { return t.role == OverlayText::Role::kLabel; }),
            1);
}

TEST(OverlayLayout, AdvisoryAloneIsAPlaqueNotALimit) {
  SpeedColumns s;
  s.advisory_mph = 35;
  const OverlayLayout l = layout_overlay({960, 540}, {}, inside_row(), s, default_scorer(), {});
  bool plaque = false;
  for (const OverlayText& t : l.texts) {
    EXPECT_NE(t.role, OverlayText::Role::kSign) << t.text;
    plaque = plaque || (t.role == OverlayText::Role::kPlaque && t.text == "35 MPH");
  }
  EXPECT_TRUE(plaque);
}

TEST(OverlayLayout, ConditionalPlaqueWords) {
  EXPECT_EQ(conditional_plaque_text("25 workers_present"), "WHEN WORKERS PRESENT");
  EXPECT_EQ(conditional_plaque_text("45 when_flashing"), "WHEN FLASHING");
}

TEST(OverlayRenderer, DrawsTheSignWhiteWithItsNumberAndKeepsTheFrameSize) {
  const CueScorer scorer = default_scorer();
  OverlayRenderer r({}, StateMachineConfig{}, scorer);
  const cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(60, 90, 60));
  SpeedColumns s;
  s.speed_limit_mph = 45;
  const cv::Mat out = r.render(frame, {}, inside_row(), s);
  ASSERT_EQ(out.size(), frame.size());
  const OverlayLayout l = layout_overlay(frame.size(), {}, inside_row(), s, scorer, {});
  // Most of the sign's face is white (a white R2-1 panel, not text on the frame).
  cv::Mat white;
  cv::inRange(out(l.sign_column), cv::Scalar(235, 235, 235), cv::Scalar(255, 255, 255), white);
  EXPECT_GT(cv::countNonZero(white), l.sign_column.area() / 2);
  EXPECT_GE(l.sign_column.height, 540 * 0.25);
  // The number is drawn in black inside its text box.
  for (const OverlayText& t : l.texts)
    if (t.text == "45") {
      cv::Mat grey;
      cv::cvtColor(out(t.box), grey, cv::COLOR_BGR2GRAY);
      EXPECT_GT(t.box.height, 540 * 0.08);
      double lo = 0;
      cv::minMaxLoc(grey, &lo);
      EXPECT_LT(lo, 40);
    }
}

std::string probe(const std::string& path, const std::string& entries) {
  const std::string cmd = "ffprobe -v error -select_streams v:0 -show_entries " + entries +
                          " -of default=nw=1:nk=1 '" + path + "' 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

TEST(OverlayVideoWriter, WritesBrowserPlayableH264WithTheIndexFirst) {
  if (std::system("command -v ffprobe >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffprobe not installed";
  const fs::path dir = fs::temp_directory_path() / ("workzone_overlay_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "overlay.mp4").string();
  {
    OverlayVideoWriter w(path, 15.0);
    for (int i = 0; i < 20; ++i) {
      cv::Mat f(181, 321, CV_8UC3, cv::Scalar(10 * i, 80, 200));  // odd sizes: yuv420p needs even ones
      cv::circle(f, {16 * i, 90}, 20, cv::Scalar(255, 255, 255), cv::FILLED);
      ASSERT_TRUE(w.write(f)) << "frame " << i;
    }
    ASSERT_TRUE(w.close());
    EXPECT_EQ(w.encoder(), "ffmpeg (libx264)");
    EXPECT_FALSE(w.write(cv::Mat(181, 321, CV_8UC3)));  // closed
  }
  EXPECT_EQ(probe(path, "stream=codec_name"), "h264");
  EXPECT_EQ(probe(path, "stream=pix_fmt"), "yuv420p");
  EXPECT_EQ(probe(path, "stream=width,height"), "320\n180");
  EXPECT_EQ(probe(path, "stream=nb_frames"), "20");
  // faststart: the moov box (the index) comes before the media data.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto moov = bytes.find("moov");
  const auto mdat = bytes.find("mdat");
  ASSERT_NE(moov, std::string::npos);
  ASSERT_NE(mdat, std::string::npos);
  EXPECT_LT(moov, mdat);
  fs::remove_all(dir);
}

TEST(OverlayVideoWriter, AnUnwritablePathIsAnErrorNamingIt) {
  OverlayVideoWriter w("/nonexistent-dir/overlay.mp4", 30.0);
  Status st = w.write(cv::Mat(64, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  if (st) st = w.close();  // ffmpeg fails on opening its output, which shows at the latest on close
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("/nonexistent-dir/overlay.mp4"), std::string::npos) << st.error().message;
}

}  // namespace
}  // namespace workzone
