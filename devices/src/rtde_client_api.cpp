// RtdeClient's public calls: thin wrappers that serialise on the command mutex and keep the bookkeeping
// (input recipe ids, the started state) that reconnect() replays.
#include <algorithm>

#include "rtde_client_impl.hpp"

namespace skinlaser::devices {

std::optional<std::size_t> RtdeOutputRecipe::indexOf(const std::string& name) const {
  auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

const rtde::Value* RtdeState::find(const std::string& name) const {
  if (!recipe) return nullptr;
  auto i = recipe->indexOf(name);
  return i && *i < values.size() ? &values[*i] : nullptr;
}

RtdeClient::RtdeClient(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}

RtdeClient::~RtdeClient() {
  m_impl->closeConnection("client destroyed");
}

Expected<std::unique_ptr<RtdeClient>> RtdeClient::connect(const std::string& host, std::uint16_t port,
                                                          const RtdeClientParams& params) {
  auto impl = std::make_unique<Impl>(host, port, params);
  if (auto opened = impl->open(); !opened) {
    impl->closeConnection("connect failed");
    return tl::unexpected(opened.error());
  }
  return std::unique_ptr<RtdeClient>(new RtdeClient(std::move(impl)));
}

int RtdeClient::protocolVersion() const {
  return m_impl->protocolVersion;
}

rtde::ControllerVersion RtdeClient::controllerVersion() const {
  std::lock_guard lock(m_impl->stateMutex);
  return m_impl->controllerVersion;
}

double RtdeClient::maxFrequency() const {
  return rtde::maxFrequency(controllerVersion());
}

double RtdeClient::outputFrequency() const {
  std::lock_guard lock(m_impl->stateMutex);
  return m_impl->outputFrequency;
}

Expected<std::shared_ptr<const RtdeOutputRecipe>> RtdeClient::setupOutputs(std::vector<std::string> names,
                                                                           double frequency) {
  std::lock_guard lock(m_impl->commandMutex);
  {
    std::lock_guard stateLock(m_impl->stateMutex);
    if (m_impl->started)
      return makeError(ErrorCode::InvalidArgument, "RTDE: pause() before changing the output recipe");
  }
  return m_impl->doSetupOutputs(std::move(names), frequency);
}

Expected<std::uint8_t> RtdeClient::setupInputs(const std::vector<std::string>& names) {
  std::lock_guard lock(m_impl->commandMutex);
  auto setup = m_impl->doSetupInputs(names);
  if (!setup) return tl::unexpected(setup.error());
  std::lock_guard stateLock(m_impl->stateMutex);
  auto& recipes = m_impl->inputRecipes;
  auto taken = [&](std::uint8_t id) {
    return std::any_of(recipes.begin(), recipes.end(), [id](const Impl::InputRecipe& r) { return r.userId == id; });
  };
  std::uint8_t userId = setup->wireId;
  for (int id = 1; taken(userId) && id < 256; ++id) userId = static_cast<std::uint8_t>(id);
  recipes.push_back({userId, setup->wireId, names, setup->types});
  return userId;
}

Expected<void> RtdeClient::start() {
  std::lock_guard lock(m_impl->commandMutex);
  return m_impl->doStart();
}

Expected<void> RtdeClient::pause() {
  std::lock_guard lock(m_impl->commandMutex);
  return m_impl->doPause();
}

Expected<void> RtdeClient::send(std::uint8_t recipeId, const std::vector<rtde::Value>& values) {
  std::lock_guard lock(m_impl->commandMutex);
  std::uint8_t wireId = 0;
  {
    std::lock_guard stateLock(m_impl->stateMutex);
    const auto& recipes = m_impl->inputRecipes;
    auto it = std::find_if(recipes.begin(), recipes.end(),
                           [recipeId](const Impl::InputRecipe& r) { return r.userId == recipeId; });
    if (it == recipes.end()) {
      return makeError(ErrorCode::NotFound, "RTDE: no input recipe with id " + std::to_string(recipeId));
    }
    if (values.size() != it->types.size()) {
      return makeError(ErrorCode::InvalidArgument, "RTDE input recipe " + std::to_string(recipeId) + " has " +
                                                       std::to_string(it->types.size()) + " fields, got " +
                                                       std::to_string(values.size()) + " values");
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (rtde::typeOf(values[i]) != it->types[i]) {
        return makeError(ErrorCode::InvalidArgument,
                         "RTDE input '" + it->names[i] + "' is " + std::string(rtde::toString(it->types[i])) +
                             ", got a " + std::string(rtde::toString(rtde::typeOf(values[i]))) + " value");
      }
    }
    wireId = it->wireId;
  }
  auto bytes = rtde::encodeDataPackage(wireId, values);
  if (!bytes) return tl::unexpected(bytes.error());
  return m_impl->sendBytes(*bytes);
}

Expected<void> RtdeClient::sendTextMessage(const std::string& message, const std::string& source,
                                           rtde::MessageLevel level) {
  std::lock_guard lock(m_impl->commandMutex);
  if (m_impl->protocolVersion < 2) {
    return makeError(ErrorCode::Unsupported, "RTDE protocol version 1 has no text message from client to controller");
  }
  auto bytes = rtde::encodeTextMessage(2, {message, source, level});
  if (!bytes) return tl::unexpected(bytes.error());
  return m_impl->sendBytes(*bytes);
}

std::vector<rtde::TextMessage> RtdeClient::takeTextMessages() {
  std::lock_guard lock(m_impl->stateMutex);
  std::vector<rtde::TextMessage> out(m_impl->messages.begin(), m_impl->messages.end());
  m_impl->messages.clear();
  return out;
}

RtdeReading RtdeClient::latest() const {
  std::lock_guard lock(m_impl->stateMutex);
  return m_impl->readingLocked(Impl::Clock::now());
}

Expected<RtdeState> RtdeClient::waitForState(std::uint64_t afterSeq, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(m_impl->stateMutex);
  const bool ok = m_impl->stateCv.wait_for(
      lock, timeout, [&] { return (m_impl->latest && m_impl->latest->seq > afterSeq) || !m_impl->linkUp; });
  if (m_impl->latest && m_impl->latest->seq > afterSeq) return *m_impl->latest;
  if (ok) return makeError(ErrorCode::Io, "RTDE link down: " + m_impl->linkError);
  return makeError(ErrorCode::NotFound, "no RTDE data package within " + std::to_string(timeout.count()) + " ms");
}

std::vector<RtdeState> RtdeClient::takeHistory() {
  std::lock_guard lock(m_impl->stateMutex);
  std::vector<RtdeState> out(std::make_move_iterator(m_impl->history.begin()),
                             std::make_move_iterator(m_impl->history.end()));
  m_impl->history.clear();
  return out;
}

void RtdeClient::setStateCallback(std::function<void(const RtdeState&)> callback) {
  std::lock_guard lock(m_impl->callbackMutex);
  m_impl->callback = std::move(callback);
}

RtdeHealth RtdeClient::health() const {
  std::lock_guard lock(m_impl->stateMutex);
  RtdeHealth h = m_impl->counters;
  const RtdeReading r = m_impl->readingLocked(Impl::Clock::now());
  h.connected = m_impl->linkUp;
  h.started = m_impl->started;
  h.stale = r.stale;
  h.reason = r.staleReason;
  return h;
}

std::string RtdeClient::readerScheduling() const {
  std::lock_guard lock(m_impl->stateMutex);
  return m_impl->readerScheduling;
}

bool RtdeClient::isConnected() const {
  return m_impl->linkUp;
}

Expected<void> RtdeClient::reconnect() {
  std::lock_guard lock(m_impl->commandMutex);
  Impl& d = *m_impl;
  d.closeConnection("reconnecting");
  bool wasStarted = false;
  std::vector<std::string> outputs;
  double frequency = 0;
  {
    std::lock_guard stateLock(d.stateMutex);
    ++d.counters.reconnects;
    wasStarted = d.started;
    d.started = false;
    d.haveLastTimestamp = false;  // a restarted controller counts its time from 0 again
    d.timestampFault = false;
    outputs = d.requestedOutputNames;
    frequency = d.requestedFrequency;
  }
  if (auto opened = d.open(); !opened) {
    d.closeConnection("reconnect failed: " + opened.error().message);
    return opened;
  }
  if (!outputs.empty()) {
    if (auto out = d.doSetupOutputs(outputs, frequency); !out) return tl::unexpected(out.error());
  }
  std::vector<Impl::InputRecipe> inputs;
  {
    std::lock_guard stateLock(d.stateMutex);
    inputs = d.inputRecipes;
  }
  for (Impl::InputRecipe& recipe : inputs) {
    auto setup = d.doSetupInputs(recipe.names);
    if (!setup) return tl::unexpected(setup.error());
    if (setup->types != recipe.types) {
      return makeError(ErrorCode::FileCorrupt,
                       "RTDE input recipe " + std::to_string(recipe.userId) + " changed its types after reconnect");
    }
    recipe.wireId = setup->wireId;
  }
  {
    std::lock_guard stateLock(d.stateMutex);
    d.inputRecipes = inputs;
  }
  if (wasStarted) return d.doStart();
  return {};
}

void RtdeClient::disconnect() {
  std::lock_guard lock(m_impl->commandMutex);
  m_impl->closeConnection("disconnected by the client");
  std::lock_guard stateLock(m_impl->stateMutex);
  m_impl->started = false;
}

}  // namespace skinlaser::devices
