#include "shot_relaxation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <queue>

#include "site_bins.hpp"

namespace skinlaser::detail {

namespace {

struct Hole {
  LatticeSite site;
  double clearance = 0;  ///< m, 3D distance to the nearest site (capped at one step)
  bool alive = true;
  int version = 0;  ///< bumped when the clearance changes (older entries of the queue are stale)
};

/// An entry of the holes' priority queue: the largest clearance first, then the lowest index.
struct HoleEntry {
  double clearance;
  std::size_t index;
  int version;
  bool operator<(const HoleEntry& o) const {
    return clearance < o.clearance || (clearance == o.clearance && index > o.index);
  }
};

class Relaxer {
 public:
  Relaxer(const RegionFrame& frame, const RegionRaster& raster, std::vector<LatticeSite> sites,
          const std::function<bool(const LatticeSite&)>& accept, const RelaxationParams& params)
      : m_frame(frame),
        m_raster(raster),
        m_sites(std::move(sites)),
        m_accept(accept),
        m_params(params),
        m_hash(raster, params.step),
        m_movable(m_sites.size(), 0) {
    for (std::size_t i = 0; i < m_sites.size(); ++i) m_hash.insert(static_cast<int>(i), m_sites[i].s, m_sites[i].t);
  }

  const std::vector<LatticeSite>& sites() const { return m_sites; }

  /// m, distance from q to its nearest site, capped at one step.
  double clearance(const LatticeSite& q) const {
    double best = m_params.step;
    m_hash.forEachNear(q.s, q.t, m_params.step, [&](int k) { best = std::min(best, (m_sites[k].x - q.x).norm()); });
    return best;
  }

  /// The (s, t) box of the sites the last successful insertRelaxed moved (before and after) and put.
  struct Box {
    double s0 = std::numeric_limits<double>::infinity(), s1 = -s0, t0 = s0, t1 = -s0;
    void extend(const LatticeSite& q) {
      s0 = std::min(s0, q.s);
      s1 = std::max(s1, q.s);
      t0 = std::min(t0, q.t);
      t1 = std::max(t1, q.t);
    }
    bool near(const LatticeSite& q, double d) const {
      return q.s >= s0 - d && q.s <= s1 + d && q.t >= t0 - d && q.t <= t1 + d;
    }
  };
  const Box& changed() const { return m_changed; }

  void add(const LatticeSite& q) {
    m_sites.push_back(q);
    m_movable.push_back(0);
    m_hash.insert(static_cast<int>(m_sites.size() - 1), q.s, q.t);
  }

  /// Puts a site at q and relaxes the sites around it; false (nothing changed) when no room was made.
  bool insertRelaxed(const LatticeSite& q) {
    add(q);
    const int fresh = static_cast<int>(m_sites.size() - 1);
    std::vector<int> group;
    const double reach = m_params.neighbourhood * m_params.step;
    m_hash.forEachNear(q.s, q.t, reach, [&](int k) {
      if ((m_sites[k].x - q.x).norm() <= reach) group.push_back(k);
    });
    std::sort(group.begin(), group.end(), [&](int a, int b) {
      const double da = (m_sites[a].x - q.x).squaredNorm(), db = (m_sites[b].x - q.x).squaredNorm();
      return da < db || (da == db && a < b);
    });
    std::vector<LatticeSite> before;
    for (const int k : group) {
      before.push_back(m_sites[k]);
      m_movable[k] = 1;
    }
    // Only sites that overlap another are moved: a queue, seeded with the new site, of the movable sites
    // whose overlap a move may have changed.
    std::vector<std::uint8_t> queued(m_sites.size(), 0);
    std::deque<int> queue{fresh};
    queued[fresh] = 1;
    // A site beyond the neighbourhood that a move runs into joins it (up to the largest neighbourhood):
    // the room is found wherever there is slack.
    const double farthest = m_params.largestNeighbourhood * m_params.step;
    std::size_t moves = 0;
    // The largest push of each window of moves, for the stall test.
    std::vector<double> windowPush{0.0};
    const auto stalled = [&] {
      const std::size_t w = windowPush.size() - 1, lag = static_cast<std::size_t>(m_params.stallLag);
      return w > lag && windowPush[w - 1] > m_params.stallFloor * m_params.step &&
             windowPush[w - 1] > m_params.stallRatio * windowPush[w - 1 - lag];
    };
    while (!queue.empty() &&
           moves <
               std::min<std::size_t>(m_params.maxMoves, static_cast<std::size_t>(m_params.iterations) * group.size())) {
      ++moves;
      const int k = queue.front();
      queue.pop_front();
      queued[k] = 0;
      double push = 0;
      const bool settled = relaxOne(k, push);
      windowPush.back() = std::max(windowPush.back(), push);
      if (moves % static_cast<std::size_t>(m_params.stallWindow) == 0) {
        windowPush.push_back(0.0);
        if (stalled()) break;
      }
      if (settled) continue;
      bool stillOverlaps = false;
      m_hash.forEachNear(m_sites[k].s, m_sites[k].t, m_params.step, [&](int j) {
        if (j == k || (m_sites[j].x - m_sites[k].x).norm() >= m_params.step * (1 - 1e-9)) return;
        stillOverlaps = true;
        if (!m_movable[j] && (m_sites[j].x - q.x).norm() <= farthest) {
          group.push_back(j);
          before.push_back(m_sites[j]);
          m_movable[j] = 1;
        }
        if (m_movable[j] && !queued[j]) {
          queued[j] = 1;
          queue.push_back(j);
        }
      });
      if (stillOverlaps && !queued[k]) {
        queued[k] = 1;
        queue.push_back(k);
      }
    }
    bool clean = queue.empty();
    if (clean) {
      for (const int k : group) clean = clean && overlapPush(k).isZero();
    }
    for (const int k : group) m_movable[k] = 0;
    if (clean) {
      m_changed = Box{};
      for (std::size_t g = 0; g < group.size(); ++g) {
        if (m_sites[group[g]].x == before[g].x) continue;
        m_changed.extend(before[g]);
        m_changed.extend(m_sites[group[g]]);
      }
      m_changed.extend(q);
      return true;
    }
    for (std::size_t g = 0; g < group.size(); ++g) move(group[g], before[g]);
    m_hash.erase(fresh, m_sites[fresh].s, m_sites[fresh].t);
    m_sites.pop_back();
    m_movable.pop_back();
    return false;
  }

 private:
  /// The push (3D) that would take site k clear of the sites nearer than a step: half the overlap with a
  /// movable one, the whole overlap with one that stays put.
  Eigen::Vector3d overlapPush(int k) const {
    const double step = m_params.step;
    Eigen::Vector3d push = Eigen::Vector3d::Zero();
    const LatticeSite& q = m_sites[k];
    m_hash.forEachNear(q.s, q.t, step, [&](int j) {
      if (j == k) return;
      const Eigen::Vector3d d = q.x - m_sites[j].x;
      const double dist = d.norm();
      if (dist >= step * (1 - 1e-9)) return;
      const Eigen::Vector3d dir = dist > 1e-12 ? Eigen::Vector3d(d / dist) : m_frame.a;
      push += (m_movable[j] ? 0.5 * m_params.overRelaxation : 1.0) * (step * (1 + m_params.overshoot) - dist) * dir;
    });
    return push;
  }

  /// One relaxation move of site k (pushLength: the push it wanted, m); true when it had nothing to move
  /// away from. A site held back by the
  /// region's edge or a shot placed before slides along it: the push turned by up to 60 degrees (and
  /// shortened by the cosine), then halved.
  bool relaxOne(int k, double& pushLength) {
    const Eigen::Vector3d push = overlapPush(k);
    pushLength = push.norm();
    if (push.isZero()) return true;
    const Eigen::Vector2d d(push.dot(m_frame.a), push.dot(m_frame.b));
    static const std::array<Eigen::Matrix2d, 5> turns = [] {
      std::array<Eigen::Matrix2d, 5> out;
      const std::array<double, 5> deg{0.0, 30.0, -30.0, 60.0, -60.0};
      for (std::size_t i = 0; i < deg.size(); ++i) {
        const double a = deg[i] * std::numbers::pi / 180;
        out[i] = std::cos(a) * Eigen::Rotation2Dd(a).toRotationMatrix();
      }
      return out;
    }();
    for (const double scale : {1.0, 0.5}) {
      for (const Eigen::Matrix2d& turn : turns) {
        const Eigen::Vector2d m = scale * (turn * d);
        const double s = m_sites[k].s + m.x(), t = m_sites[k].t + m.y();
        const LatticeSite q{s, t, m_frame.toWorld(s, t, m_raster.height(s, t))};
        if (!m_accept(q)) continue;
        move(k, q);
        return false;
      }
    }
    return false;
  }

  void move(int k, const LatticeSite& q) {
    m_hash.erase(k, m_sites[k].s, m_sites[k].t);
    m_sites[k] = q;
    m_hash.insert(k, q.s, q.t);
  }

  const RegionFrame& m_frame;
  const RegionRaster& m_raster;
  std::vector<LatticeSite> m_sites;
  const std::function<bool(const LatticeSite&)>& m_accept;
  RelaxationParams m_params;
  SiteBins m_hash;
  std::vector<std::uint8_t> m_movable;
  Box m_changed;
};

}  // namespace

std::vector<LatticeSite> relaxAndInsert(const RegionFrame& frame, const RegionRaster& raster,
                                        const std::vector<std::uint8_t>& fits, std::vector<LatticeSite*>& sites,
                                        const std::function<bool(const LatticeSite&)>& accept,
                                        const RelaxationParams& params) {
  const std::size_t original = sites.size();
  std::vector<LatticeSite> start;
  start.reserve(original);
  for (const LatticeSite* s : sites) start.push_back(*s);
  Relaxer relaxer(frame, raster, std::move(start), accept, params);

  // Candidate holes: admissible cells about a quarter of a step apart.
  std::vector<Hole> holes;
  const int stride = std::max(1, static_cast<int>(std::lround(0.25 * params.step / raster.cell())));
  for (int row = stride / 2; row < raster.rows(); row += stride) {
    for (int col = stride / 2; col < raster.cols(); col += stride) {
      const std::size_t k =
          static_cast<std::size_t>(row) * static_cast<std::size_t>(raster.cols()) + static_cast<std::size_t>(col);
      if (!fits[k]) continue;
      const double s = raster.cellS(k), t = raster.cellT(k);
      Hole h{{s, t, frame.toWorld(s, t, raster.height(s, t))}};
      if (!accept(h.site)) continue;
      h.clearance = relaxer.clearance(h.site);
      holes.push_back(h);
    }
  }
  const double smallest = params.smallestHole * params.step;
  std::priority_queue<HoleEntry> queue;
  for (std::size_t i = 0; i < holes.size(); ++i) queue.push({holes[i].clearance, i, 0});
  int failed = 0;
  while (failed < params.failedHoles && !queue.empty()) {
    const HoleEntry top = queue.top();
    queue.pop();
    Hole& best = holes[top.index];
    if (!best.alive || top.version != best.version) continue;
    if (best.clearance < smallest) break;
    const LatticeSite q = best.site;
    bool changed = true;
    Relaxer::Box box;
    if (best.clearance >= params.step * (1 - 1e-9)) {
      relaxer.add(q);
      box.extend(q);
    } else if (relaxer.insertRelaxed(q)) {
      box = relaxer.changed();
      failed = 0;
    } else {
      ++failed;
      changed = false;
      for (Hole& h : holes) {
        if (std::hypot(h.site.s - q.s, h.site.t - q.t) < params.triedRadius * params.step) h.alive = false;
      }
    }
    if (changed) {
      // The holes within a step of where sites went or came from have a new clearance.
      for (std::size_t i = 0; i < holes.size(); ++i) {
        Hole& h = holes[i];
        if (!h.alive || !box.near(h.site, params.step)) continue;
        h.clearance = relaxer.clearance(h.site);
        queue.push({h.clearance, i, ++h.version});
      }
    }
  }
  const std::vector<LatticeSite>& out = relaxer.sites();
  for (std::size_t i = 0; i < original; ++i) *sites[i] = out[i];
  return {out.begin() + static_cast<std::ptrdiff_t>(original), out.end()};
}

}  // namespace skinlaser::detail
