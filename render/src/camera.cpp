#include "render/camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/screen_selection.hpp"

namespace skinlaser::render {
namespace {

constexpr float kMaxPitch = 89.9f * 3.14159265358979f / 180.0f;

}  // namespace

Eigen::Matrix4f perspective(float fovY, float aspect, float nearPlane, float farPlane) {
  const float f = 1.0f / std::tan(0.5f * fovY);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = -(farPlane + nearPlane) / (farPlane - nearPlane);
  p(2, 3) = -2.0f * farPlane * nearPlane / (farPlane - nearPlane);
  p(3, 2) = -1.0f;
  return p;
}

// The pinhole camera's OpenGL matrices are the pipeline's (screen_selection.hpp), so that what the viewer
// draws and what a lasso drawn on it selects share one projection.
Eigen::Matrix4f projectionFromIntrinsics(const CameraIntrinsics& k, float nearPlane, float farPlane) {
  return screenViewFromCamera(k, Pose::Identity(), nearPlane, farPlane).projection.cast<float>();
}

Eigen::Matrix4f viewFromPose(const Pose& T_W_C) {
  return screenViewFromCamera(CameraIntrinsics{}, T_W_C).view.cast<float>();
}

Eigen::Matrix4f lookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f back = (eye - target).normalized();  // eye z axis
  const Eigen::Vector3f right = up.cross(back).normalized();
  const Eigen::Vector3f trueUp = back.cross(right);
  Eigen::Matrix4f v = Eigen::Matrix4f::Identity();
  v.block<1, 3>(0, 0) = right.transpose();
  v.block<1, 3>(1, 0) = trueUp.transpose();
  v.block<1, 3>(2, 0) = back.transpose();
  v(0, 3) = -right.dot(eye);
  v(1, 3) = -trueUp.dot(eye);
  v(2, 3) = -back.dot(eye);
  return v;
}

float linearDepth(float d, float nearPlane, float farPlane) {
  if (!(d < 1.0f)) return std::numeric_limits<float>::infinity();
  const double n = nearPlane, f = farPlane;
  const double zNdc = 2.0 * double(d) - 1.0;
  return float(2.0 * f * n / ((f + n) - zNdc * (f - n)));
}

void OrbitCamera::setDistance(float distance) {
  if (distance > 0.0f && std::isfinite(distance)) m_distance = distance;
}

void OrbitCamera::setYawPitch(float yaw, float pitch) {
  m_yaw = yaw;
  m_pitch = std::clamp(pitch, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::setClipPlanes(float nearPlane, float farPlane) {
  if (nearPlane > 0.0f && farPlane > nearPlane) {
    m_near = nearPlane;
    m_far = farPlane;
  }
}

void OrbitCamera::orbit(float dyaw, float dpitch) {
  setYawPitch(m_yaw + dyaw, m_pitch + dpitch);
}

void OrbitCamera::pan(float dx, float dy) {
  const float viewHeight = 2.0f * m_distance * std::tan(0.5f * m_fovY);
  m_target += (-dx * right() + dy * up()) * viewHeight;
}

void OrbitCamera::zoom(float factor) {
  if (factor > 0.0f && std::isfinite(factor)) m_distance /= factor;
}

void OrbitCamera::fit(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float aspect, float margin) {
  m_target = 0.5f * (lo + hi);
  const float tanY = std::tan(0.5f * m_fovY) / std::max(margin, 1e-3f);
  const float tanX = tanY * aspect;
  const Eigen::Vector3f r = right(), u = up(), back = -forward();
  // A corner at offset (x, y, z) in the eye axes (z towards the eye) stays in view when
  // |x| <= tanX (distance - z) and |y| <= tanY (distance - z).
  float distance = 0.0f, radius = 0.0f;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f corner((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    const Eigen::Vector3f d = corner - m_target;
    const float z = d.dot(back);
    distance = std::max({distance, z + std::abs(d.dot(r)) / tanX, z + std::abs(d.dot(u)) / tanY});
    radius = std::max(radius, d.norm());
  }
  if (!(radius > 0.0f)) radius = 1e-3f;
  m_distance = std::max(distance, 1e-3f);
  // Near and far bracket the box's bounding sphere (with a floor that keeps depth precision).
  m_near = std::max(m_distance - 1.5f * radius, 0.02f * m_distance);
  m_far = m_distance + 1.5f * radius;
}

Eigen::Vector3f OrbitCamera::forward() const {
  const Eigen::Vector3f toEye(std::sin(m_yaw) * std::cos(m_pitch), std::sin(m_pitch),
                              std::cos(m_yaw) * std::cos(m_pitch));
  return -toEye;
}

Eigen::Vector3f OrbitCamera::right() const {
  return Eigen::Vector3f(std::cos(m_yaw), 0.0f, -std::sin(m_yaw));
}

Eigen::Vector3f OrbitCamera::up() const {
  return right().cross(forward());
}

Eigen::Vector3f OrbitCamera::eye() const {
  return m_target - m_distance * forward();
}

Eigen::Matrix4f OrbitCamera::viewMatrix() const {
  return lookAt(eye(), m_target, Eigen::Vector3f::UnitY());
}

Eigen::Matrix4f OrbitCamera::projectionMatrix(float aspect) const {
  return perspective(m_fovY, aspect, m_near, m_far);
}

}  // namespace skinlaser::render
