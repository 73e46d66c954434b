#pragma once
// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT), for state that real-time threads share with
// ordinary ones: while a SCHED_FIFO thread waits for it, the thread holding it runs at the waiter's
// priority. With a plain mutex an ordinary thread that a busy machine preempts while it holds the lock
// stalls the real-time thread behind it (priority inversion): the RTDE keepalive behind a command's send,
// the simulated controller's input reader behind a camera frame's pose lookup. A Lockable: use it with
// std::lock_guard, std::unique_lock and std::condition_variable_any.
#include <pthread.h>

namespace skinlaser::devices {

class PriorityInheritanceMutex {
 public:
  PriorityInheritanceMutex() {
    pthread_mutexattr_t attributes;
    pthread_mutexattr_init(&attributes);
    pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&m_mutex, &attributes);
    pthread_mutexattr_destroy(&attributes);
  }
  ~PriorityInheritanceMutex() { pthread_mutex_destroy(&m_mutex); }
  PriorityInheritanceMutex(const PriorityInheritanceMutex&) = delete;
  PriorityInheritanceMutex& operator=(const PriorityInheritanceMutex&) = delete;

  void lock() { pthread_mutex_lock(&m_mutex); }
  bool try_lock() { return pthread_mutex_trylock(&m_mutex) == 0; }
  void unlock() { pthread_mutex_unlock(&m_mutex); }

 private:
  pthread_mutex_t m_mutex;
};

}  // namespace skinlaser::devices
