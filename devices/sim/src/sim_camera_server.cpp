#include "sim/sim_camera_server.hpp"

#include <poll.h>

#include <atomic>
#include <condition_variable>
#include <exception>
#include <future>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "devices/tcp_socket.hpp"
#include "render/render_context.hpp"
#include "sim/thread_per_client_server.hpp"

namespace skinlaser::sim {

namespace simcam = devices::simcam;
using Clock = std::chrono::steady_clock;

namespace {
constexpr std::chrono::milliseconds kPollInterval{100};  // how often idle threads look at the stop flag
constexpr std::chrono::milliseconds kIoTimeout{2000};

/// Device time of the simulated camera: CLOCK_MONOTONIC (steady_clock), seconds; shared by every
/// process of the machine, so the console can compare it with its own clock.
double monotonicSeconds() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}
}  // namespace

struct SimCameraServer::Impl {
  SimCameraServerParams params;
  PoseProvider T_B_E, T_B_H;
  TriangleMesh head;  // handed to the render thread, cleared once uploaded
  std::uint32_t streamId = 1;

  std::atomic<bool> stop{false};
  mutable std::mutex mutex;
  std::condition_variable frameCv;  // a new frame or a render error; also the stop signal
  std::shared_ptr<const devices::RgbdFrame> latest;
  std::shared_ptr<const std::vector<std::uint8_t>> latestEncoded;
  std::string lastError;
  std::uint64_t errorCount = 0;

  std::thread renderThread;
  ThreadPerClientServer clients;

  void renderLoop(std::promise<Expected<void>> ready);
  bool admitClient(devices::TcpSocket& socket, std::size_t live);
  void serveClient(devices::TcpSocket socket);
  void setError(const std::string& message) {
    std::lock_guard lock(mutex);
    lastError = message;
    ++errorCount;
    frameCv.notify_all();
  }
};

void SimCameraServer::Impl::renderLoop(std::promise<Expected<void>> ready) {
  auto context = render::createHeadlessContext();
  if (!context) return ready.set_value(tl::unexpected(context.error()));
  auto renderer = SimCameraRenderer::create(head, params.camera);
  if (!renderer) return ready.set_value(tl::unexpected(renderer.error()));
  head = TriangleMesh();
  ready.set_value({});

  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / params.frameRate));
  auto next = Clock::now();
  std::uint64_t sequence = 0;
  while (!stop) {
    if (clients.clientCount() == 0) {
      // Nobody streams: render nothing (a frame costs most of the simulator's CPU) until a client comes.
      std::unique_lock lock(mutex);
      frameCv.wait_for(lock, kPollInterval, [this] { return stop.load() || clients.clientCount() > 0; });
      next = Clock::now();
      continue;
    }
    try {
      const Pose T_B_C = T_B_E() * params.T_E_C;
      const Pose head_pose = T_B_H();
      const double timestamp = monotonicSeconds();
      auto images = renderer->render(T_B_C, head_pose, params.seed * 0x100000001B3ull + sequence + 1);
      if (!images) {
        setError("rendering failed: " + images.error().message);
      } else {
        auto frame = std::make_shared<devices::RgbdFrame>();
        frame->color = std::move(images->color);
        frame->depth = std::move(images->depth);
        frame->K = params.camera.intrinsics;
        frame->timestamp = timestamp;
        frame->sequence = ++sequence;
        frame->T_B_C = T_B_C;
        auto encoded = simcam::encodeFrame(*frame, streamId);
        if (!encoded) {
          setError("encoding failed: " + encoded.error().message);
        } else {
          std::lock_guard lock(mutex);
          latest = std::move(frame);
          latestEncoded = std::make_shared<const std::vector<std::uint8_t>>(std::move(*encoded));
          lastError.clear();
          frameCv.notify_all();
        }
      }
    } catch (const std::exception& e) {
      setError(std::string("pose provider failed: ") + e.what());
    }
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now;  // behind: render the next frame at once, do not try to catch up
    std::unique_lock lock(mutex);
    frameCv.wait_until(lock, next, [this] { return stop.load(); });
  }
}

bool SimCameraServer::Impl::admitClient(devices::TcpSocket& socket, std::size_t live) {
  if (live < std::size_t(params.maxClients)) return true;
  const auto reply = simcam::encodeErrorReply("too many clients (" + std::to_string(params.maxClients) + ")", streamId);
  (void)socket.sendAll(reply.data(), reply.size(), kIoTimeout);
  return false;
}

void SimCameraServer::Impl::serveClient(devices::TcpSocket socket) {
  {
    std::lock_guard lock(mutex);
    frameCv.notify_all();  // wakes the render thread, idle while nobody streams
  }
  std::vector<std::uint8_t> request(simcam::kRequestSize);
  while (!stop) {
    pollfd p{socket.fd(), POLLIN, 0};
    const int rc = ::poll(&p, 1, int(kPollInterval.count()));
    if (rc == 0) continue;
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) return;
    if (!socket.recvExact(request.data(), request.size(), kIoTimeout)) return;  // client left
    auto decoded = simcam::decodeRequest(request.data(), request.size());
    if (!decoded) {  // bad input: say why, then close (the stream is out of step)
      const auto reply = simcam::encodeErrorReply(decoded.error().message, streamId);
      (void)socket.sendAll(reply.data(), reply.size(), kIoTimeout);
      return;
    }
    const std::uint64_t after = decoded->streamId == streamId ? decoded->afterSequence : 0;
    const auto deadline = Clock::now() + std::chrono::milliseconds(std::min(decoded->maxWaitMs, simcam::kMaxWaitMs));
    std::shared_ptr<const std::vector<std::uint8_t>> reply;
    std::string error;
    {
      std::unique_lock lock(mutex);
      const std::uint64_t errorsBefore = errorCount;
      frameCv.wait_until(lock, deadline, [&] {
        return stop.load() || (latest && latest->sequence > after) || errorCount != errorsBefore;
      });
      if (latest && latest->sequence > after) {
        reply = latestEncoded;
      } else if (!lastError.empty()) {
        error = lastError;
      }
    }
    if (stop) return;
    if (reply) {
      if (!socket.sendAll(reply->data(), reply->size(), kIoTimeout)) return;
    } else {
      const auto bytes = error.empty() ? simcam::encodeNoNewFrame(streamId) : simcam::encodeErrorReply(error, streamId);
      if (!socket.sendAll(bytes.data(), bytes.size(), kIoTimeout)) return;
    }
  }
}

Expected<std::unique_ptr<SimCameraServer>> SimCameraServer::start(const TriangleMesh& head, PoseProvider T_B_E,
                                                                  PoseProvider T_B_H,
                                                                  const SimCameraServerParams& params) {
  if (!T_B_E || !T_B_H) return makeError(ErrorCode::InvalidArgument, "sim camera: pose providers must be set");
  if (!(params.frameRate > 0 && params.frameRate <= 1000))
    return makeError(ErrorCode::InvalidArgument, "sim camera: frame rate must be in (0, 1000] Hz");
  if (params.maxClients < 1) return makeError(ErrorCode::InvalidArgument, "sim camera: maxClients must be >= 1");
  if (auto ok = validate(params.camera); !ok) return tl::unexpected(ok.error());
  auto impl = std::make_unique<Impl>();
  impl->params = params;
  impl->T_B_E = std::move(T_B_E);
  impl->T_B_H = std::move(T_B_H);
  impl->head = head;
  std::random_device random;
  impl->streamId = std::uniform_int_distribution<std::uint32_t>(1, 0xFFFFFFFFu)(random);
  auto listener = devices::TcpListener::listen(params.host, params.port);
  if (!listener)
    return makeError(listener.error().code, "sim camera: cannot listen on " + params.host + ":" +
                                                std::to_string(params.port) + ": " + listener.error().message);

  std::promise<Expected<void>> ready;
  auto readyFuture = ready.get_future();
  Impl* raw = impl.get();
  impl->renderThread = std::thread([raw, r = std::move(ready)]() mutable { raw->renderLoop(std::move(r)); });
  auto started = readyFuture.get();
  if (!started) {
    impl->renderThread.join();
    return makeError(started.error().code, "sim camera: " + started.error().message);
  }
  ThreadPerClientServer::Options options{.acceptPoll = kPollInterval};
  options.admit = [raw](devices::TcpSocket& socket, std::size_t live) { return raw->admitClient(socket, live); };
  auto serve = [raw](devices::TcpSocket socket) { raw->serveClient(std::move(socket)); };
  impl->clients.start(std::move(*listener), serve, std::move(options));
  return std::unique_ptr<SimCameraServer>(new SimCameraServer(std::move(impl)));
}

SimCameraServer::SimCameraServer(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}

SimCameraServer::~SimCameraServer() {
  {
    std::lock_guard lock(m_impl->mutex);
    m_impl->stop = true;
    m_impl->frameCv.notify_all();
  }
  if (m_impl->renderThread.joinable()) m_impl->renderThread.join();
  m_impl->clients.stop();
}

std::uint16_t SimCameraServer::port() const {
  return m_impl->clients.port();
}

std::uint64_t SimCameraServer::framesRendered() const {
  std::lock_guard lock(m_impl->mutex);
  return m_impl->latest ? m_impl->latest->sequence : 0;
}

std::optional<devices::RgbdFrame> SimCameraServer::latestFrame() const {
  std::lock_guard lock(m_impl->mutex);
  if (!m_impl->latest) return std::nullopt;
  return *m_impl->latest;
}

std::string SimCameraServer::lastError() const {
  std::lock_guard lock(m_impl->mutex);
  return m_impl->lastError;
}

int SimCameraServer::connectedClients() const {
  return int(m_impl->clients.clientCount());
}

}  // namespace skinlaser::sim
