// The output stream of one RTDE connection. Packages go out on the robot's control cycles
// origin + k * decimation (decimation = floor(controlRate / f)), each stamped with that cycle's controller
// time, so consecutive timestamps differ by exactly decimation / controlRate. The thread wakes at
// absolute deadlines on the steady clock, extrapolated from an anchor (a cycle number and the time it
// was first seen): no drift, however long each send takes. The deadline aims a little before the
// expected cycle; if the robot is not there yet the thread polls in steps of period/8 and re-anchors on
// the cycle it sees arrive, which keeps the phase locked to the robot's stepping. When this thread was
// late (descheduled on a loaded host) it catches up from the robot's recent end-of-cycle snapshots, so
// every package of the grid goes out with its own cycle's data; only a delay beyond SimRobot::kRecentCycles
// skips packages, as a busy controller would.
#include "rtde_server_impl.hpp"

namespace skinlaser::sim {

namespace rtde = devices::rtde;
using Clock = std::chrono::steady_clock;

void RtdeSession::startStreaming() {
  const RobotSnapshot snap = m_server.robot.snapshot();
  m_streaming = true;
  m_origin = m_target = m_anchorSeq = snap.seq;
  m_anchorTime = m_deadline = Clock::now();  // the first package goes out at once
  m_behind = false;
}

RtdeSession::End RtdeSession::streamTick(Clock::time_point now) {
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(m_server.robot.controlPeriod()));
  const std::uint64_t n = m_output->decimation;
  const RobotSnapshot snap = m_server.robot.snapshot();
  auto scheduleTarget = [&] {
    m_deadline = m_anchorTime + static_cast<Clock::rep>(m_target - m_anchorSeq) * period - period / 4;
  };

  if (snap.seq < m_target) {  // the robot has not reached the cycle yet: poll for it
    if (!m_behind) {
      m_behind = true;
      m_behindSince = now;
    }
    m_deadline = now + (now - m_behindSince > 2 * period ? period : period / 8);
    return End::None;
  }
  if (snap.seq > m_target) {  // this thread was late
    if (const std::optional<RobotSnapshot> past = m_server.robot.snapshotOfCycle(m_target)) {
      if (End e = sendSnapshot(*past); e != End::None) return e;
      m_target += n;
      m_behind = false;
      m_deadline = now;  // at once: the next package is due (or overdue) too
      return End::None;
    }
    // Too far behind: aim at the next cycle on the grid.
    m_target = m_origin + (snap.seq - m_origin + n - 1) / n * n;
    if (snap.seq != m_target) {
      m_anchorSeq = snap.seq;
      m_anchorTime = now;
      m_behind = false;
      scheduleTarget();
      return End::None;
    }
  }
  if (m_behind) {  // the cycle arrived while polling: a precise anchor
    m_anchorSeq = snap.seq;
    m_anchorTime = now;
    m_behind = false;
  } else {
    m_anchorTime -= period / 8;  // already there on arrival: probe earlier next time
  }

  if (End e = sendSnapshot(snap); e != End::None) return e;
  m_target += n;
  scheduleTarget();
  return End::None;
}

RtdeSession::End RtdeSession::sendSnapshot(const RobotSnapshot& snap) {
  std::vector<rtde::Value> values;
  values.reserve(m_output->getters.size());
  for (const auto& get : m_output->getters) values.push_back(get(snap));
  const std::optional<std::uint8_t> id =
      rtde::outputsCarryRecipeId(m_version) ? std::optional<std::uint8_t>(1) : std::nullopt;
  auto bytes = rtde::encodeDataPackage(id, values);
  if (!bytes) return End::None;  // cannot happen: recipes are at most 2048 bytes of names
  if (End e = send(*bytes); e != End::None) return e;
  m_server.count(&RtdeServerStats::dataPackagesSent);
  return End::None;
}

}  // namespace skinlaser::sim
