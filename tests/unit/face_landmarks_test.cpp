// The dlib wrapper against dlib's own output: the example photos' XML landmarks were made by
// shape_predictor_68_face_landmarks.dat on dlib's HOG detections, so the wrapper must reproduce them (seeded
// with the XML boxes: to a fraction of a pixel; on its own detections: mean error under 1.5 px). Also: no
// face (dogs.jpg) is an error the operator can act on; several faces (bald_guys.jpg): the one nearest the
// image centre, and the count. Skipped when the shared data is absent.
#include "pipeline/face_landmarks.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

using namespace skinlaser;

namespace {

const std::string kDir = std::string(LASER_TEST_DATA) + "/faces/dlib";

struct XmlFace {
  FaceBox box;
  std::array<Eigen::Vector2d, 68> parts{};
};

/// image file -> faces, from dlib's imglab XML (boxes: top, left, width, height; 68 parts each).
std::map<std::string, std::vector<XmlFace>> readImglab(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  std::map<std::string, std::vector<XmlFace>> out;
  const std::regex image(R"(<image file='([^']+)')"),
      box(R"(<box top='(-?\d+)' left='(-?\d+)' width='(\d+)' height='(\d+)')"),
      part(R"(<part name='(\d+)' x='(-?\d+)' y='(-?\d+)'/>)");
  std::string current;
  std::istringstream lines(s);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, image)) {
      current = m[1];
      out[current];
    } else if (std::regex_search(line, m, box)) {
      const double top = std::stod(m[1]), left = std::stod(m[2]), w = std::stod(m[3]), h = std::stod(m[4]);
      out[current].push_back({FaceBox{left, top, left + w - 1, top + h - 1}, {}});
    } else if (std::regex_search(line, m, part)) {
      out[current].back().parts.at(static_cast<std::size_t>(std::stoi(m[1]))) = {std::stod(m[2]), std::stod(m[3])};
    }
  }
  return out;
}

double meanError(const std::array<Eigen::Vector2d, 68>& a, const std::array<Eigen::Vector2d, 68>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < 68; ++i) sum += (a[i] - b[i]).norm();
  return sum / 68;
}

double overlap(const FaceBox& a, const FaceBox& b) {  // intersection over union
  const double w = std::min(a.right, b.right) - std::max(a.left, b.left) + 1;
  const double h = std::min(a.bottom, b.bottom) - std::max(a.top, b.top) + 1;
  if (w <= 0 || h <= 0) return 0;
  const double i = w * h;
  return i / ((a.width() + 1) * (a.height() + 1) + (b.width() + 1) * (b.height() + 1) - i);
}

class FaceLandmarks : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kDir)) GTEST_SKIP() << kDir << " absent";
    auto l = FaceLandmarker::create();
    ASSERT_TRUE(l) << l.error().message;
    m_landmarker.emplace(std::move(*l));
  }
  std::optional<FaceLandmarker> m_landmarker;
};

}  // namespace

TEST_F(FaceLandmarks, ReproducesDlibsOwnLandmarksOnItsExamplePhotos) {
  std::size_t faces = 0, detected = 0;
  double seededSum = 0, seededWorst = 0, detectedSum = 0;
  for (const char* xml : {"training_with_face_landmarks.xml", "testing_with_face_landmarks.xml"}) {
    for (const auto& [file, truth] : readImglab(kDir + "/" + xml)) {
      auto image = readImage(kDir + "/" + file);
      ASSERT_TRUE(image) << image.error().message;
      const std::vector<FaceDetection> found = m_landmarker->detectAll(*image);
      for (const XmlFace& t : truth) {
        ++faces;
        const double seeded = meanError(m_landmarker->landmarksInBox(*image, t.box).landmarks, t.parts);
        seededSum += seeded;
        seededWorst = std::max(seededWorst, seeded);
        // The detection that is this face (boxes overlapping by more than half).
        const FaceDetection* match = nullptr;
        for (const FaceDetection& d : found) {
          if (overlap(d.box, t.box) > 0.5 && (!match || overlap(d.box, t.box) > overlap(match->box, t.box))) match = &d;
        }
        if (!match) continue;
        ++detected;
        detectedSum += meanError(match->landmarks, t.parts);
      }
    }
  }
  ASSERT_EQ(faces, 43u);
  std::cout << faces << " faces; seeded with the XML boxes: mean " << seededSum / faces << " px (worst face "
            << seededWorst << "); HOG found " << detected << ", their landmarks mean " << detectedSum / detected
            << " px\n";
  EXPECT_LT(seededSum / faces, 0.25);
  EXPECT_LT(seededWorst, 2.0);
  EXPECT_GE(detected, 41u);  // the XML was made on these detections (all 43 found here)
  EXPECT_LT(detectedSum / detected, 1.5);
}

TEST_F(FaceLandmarks, NoFaceIsAnErrorTheOperatorCanActOn) {
  auto image = readImage(kDir + "/dogs.jpg");
  ASSERT_TRUE(image) << image.error().message;
  auto face = m_landmarker->detectPrimary(*image);
  ASSERT_FALSE(face);
  EXPECT_EQ(face.error().code, ErrorCode::NotFound);
  EXPECT_NE(face.error().message.find("retry"), std::string::npos) << face.error().message;
}

TEST_F(FaceLandmarks, SeveralFacesTakeTheOneNearestTheImageCentre) {
  auto image = readImage(kDir + "/bald_guys.jpg");
  ASSERT_TRUE(image) << image.error().message;
  const std::vector<FaceDetection> all = m_landmarker->detectAll(*image);
  auto face = m_landmarker->detectPrimary(*image);
  ASSERT_TRUE(face) << face.error().message;
  std::cout << "bald_guys.jpg: " << all.size() << " faces\n";
  EXPECT_GE(all.size(), 20u);
  EXPECT_EQ(face->facesFound, all.size());
  const Eigen::Vector2d centre(image->width / 2.0, image->height / 2.0);
  for (const FaceDetection& d : all) {
    EXPECT_LE((face->face.box.center() - centre).norm(), (d.box.center() - centre).norm() + 1e-9);
  }
}

TEST(FaceLandmarkModel, AMissingModelFileIsAnErrorNamingIt) {
  FaceLandmarkerParams p;
  p.modelPath = "/nonexistent/shape_predictor.dat";
  auto l = FaceLandmarker::create(p);
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("/nonexistent/shape_predictor.dat"), std::string::npos) << l.error().message;
}
