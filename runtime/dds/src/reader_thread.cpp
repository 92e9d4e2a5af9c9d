#include "edgestamp/dds/reader_thread.hpp"

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>

#include <utility>

namespace edgestamp {

namespace dds = eprosima::fastdds::dds;

ReaderThread::ReaderThread(dds::DataReader* reader, Take take)
    : reader_(reader), take_(std::move(take)) {
  dds::StatusCondition& condition = reader_->get_statuscondition();
  condition.set_enabled_statuses(dds::StatusMask::data_available());
  waitset_.attach_condition(condition);
  waitset_.attach_condition(stop_);
  thread_ = std::thread([this] { run(); });
}

ReaderThread::~ReaderThread() {
  stop_.set_trigger_value(true);
  if (thread_.joinable()) thread_.join();
  waitset_.detach_condition(stop_);
  waitset_.detach_condition(reader_->get_statuscondition());
}

void ReaderThread::run() {
  dds::ConditionSeq active;
  for (;;) {
    // No timeout: the guard condition ends the wait at shutdown.
    if (waitset_.wait(active, eprosima::fastrtps::c_TimeInfinite) != ReturnCode_t::RETCODE_OK) {
      continue;
    }
    if (stop_.get_trigger_value()) return;
    // Taking resets data_available; a sample that arrives during the take triggers it again.
    take_(reader_);
  }
}

}  // namespace edgestamp
