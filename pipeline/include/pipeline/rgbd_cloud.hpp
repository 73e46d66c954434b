#pragma once
// One RGB-D view to a coloured cloud: the face's crop (the detected box grown by a margin, clipped to the
// image) of the colour and registered depth images, back-projected with K and carried into the base frame
// with the camera's pose at the capture (T_B_C = T_B_E T_E_C, T_B_E measured by the robot).
#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/image.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

/// Pixel rectangle, inclusive bounds.
struct PixelRect {
  int left = 0, top = 0, right = -1, bottom = -1;
  bool empty() const { return right < left || bottom < top; }
  int width() const { return right - left + 1; }
  int height() const { return bottom - top + 1; }
};

/// How far the crop reaches past dlib's face box (which spans brows to chin), as fractions of its size: up
/// far enough for the forehead band the segmentation treats (0.45 of the nasion-chin distance above the
/// brows), at the sides far enough that a view 40 degrees round the head still holds the skin in front of
/// the ear (with 0.25 the Lee Perry-Smith scan left holes of up to 3.3 mm radius there), a margin below.
struct FaceCropMargins {
  double sides = 0.4;
  double top = 0.6;
  double bottom = 0.25;
};

/// The face box grown by the margins, clipped to a width x height image. Errors: a box or margin that is
/// not finite or negative, or nothing of it left on the image.
Expected<PixelRect> faceCrop(const FaceBox& box, int width, int height, const FaceCropMargins& margins = {});

struct RgbdCloudParams {
  double minDepth = 0.15;  ///< m: nearer depths are invalid (the sensor's minimum range)
  double maxDepth = 1.2;   ///< m: farther ones are the room behind the patient
};

/// The crop's valid pixels as points in B (organized: one point per crop pixel, NaN where the depth is
/// invalid), colour from the colour image, no normals. `depth` in mm (0 = invalid), the same size as
/// `color` and K. Errors: size mismatch, an empty crop, a crop without one valid depth.
Expected<Cloud> rgbdToCloud(const Image8& color, const Image16& depth, const CameraIntrinsics& K, const Pose& T_B_C,
                            const PixelRect& crop, const RgbdCloudParams& params = {});

/// The pixels of an organized cloud inside `crop` (organized too). Errors: not organized, empty crop.
Expected<Cloud> cropOrganized(const Cloud& cloud, const PixelRect& crop);

}  // namespace skinlaser
