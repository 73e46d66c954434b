#pragma once
// Face detection (dlib's HOG frontal detector) and the 68-point landmarks (dlib's shape predictor,
// Kazemi & Sullivan 2014) in iBUG 300-W order: jaw 0-16, brows 17-26, nose 27-35, eyes 36-47,
// mouth 48-67. Coordinates are pixels with (0, 0) at the centre of the top-left pixel.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/image.hpp"

namespace skinlaser {

/// The 68 points of dlib's model in iBUG 300-W order (pixels).
using Landmarks2d = std::array<Eigen::Vector2d, 68>;

/// Debian's libdlib-data installs the model here. Its training data (iBUG 300-W) excludes
/// commercial use: a product must be able to point this elsewhere (cell configuration).
inline constexpr const char* kDefaultLandmarkModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

struct FaceLandmarkerParams {
  std::string modelPath = kDefaultLandmarkModel;
  int upsample = 1;              ///< image pyramid-up steps before detection (finds smaller faces)
  double adjustThreshold = 0.0;  ///< detector score threshold offset (dlib's adjust_threshold)
};

struct FaceBox {
  double left = 0, top = 0, right = 0, bottom = 0;
  Eigen::Vector2d center() const { return {(left + right) / 2, (top + bottom) / 2}; }
  double width() const { return right - left; }
  double height() const { return bottom - top; }
};

struct FaceDetection {
  FaceBox box;
  double score = 0;  ///< detector confidence
  Landmarks2d landmarks;
};

struct PrimaryFace {
  FaceDetection face;
  std::size_t facesFound = 1;  ///< > 1: the one nearest the image centre was taken
};

class FaceLandmarker {
 public:
  /// Loads the shape predictor; a missing or corrupt model file is an error naming the path.
  static Expected<FaceLandmarker> create(const FaceLandmarkerParams& params = {});
  FaceLandmarker(FaceLandmarker&&) noexcept;
  FaceLandmarker& operator=(FaceLandmarker&&) noexcept;
  ~FaceLandmarker();

  /// Every face the detector finds, with landmarks (may be empty).
  std::vector<FaceDetection> detectAll(const Image8& image) const;
  /// Landmarks on a given box (no detection).
  FaceDetection landmarksInBox(const Image8& image, const FaceBox& box) const;
  /// The face nearest the image centre; ErrorCode::NotFound (with a hint for the operator) if none.
  Expected<PrimaryFace> detectPrimary(const Image8& image) const;

 private:
  struct Impl;
  explicit FaceLandmarker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser
