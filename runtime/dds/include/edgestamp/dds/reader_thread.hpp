// dds.reader: waitset. A thread of our own waits on a reader's status condition for
// data_available and then runs the same take as a listener would, instead of Fast DDS calling
// the listener on its own thread. The thread is ours: it inherits the process's --cpu and
// --fifo, and a control stack can give it its own core.
#pragma once

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>

#include <functional>
#include <thread>

namespace edgestamp {

class ReaderThread {
 public:
  using Take = std::function<void(eprosima::fastdds::dds::DataReader*)>;

  // Starts waiting at once. The reader must have been created without data_available on its
  // listener (DdsContext::create_reader(..., data_on_listener = false)) and outlive this.
  ReaderThread(eprosima::fastdds::dds::DataReader* reader, Take take);
  // Wakes the thread and joins it: no take runs once this returns.
  ~ReaderThread();
  ReaderThread(const ReaderThread&) = delete;
  ReaderThread& operator=(const ReaderThread&) = delete;

 private:
  void run();

  eprosima::fastdds::dds::DataReader* reader_;
  Take take_;
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::GuardCondition stop_;
  std::thread thread_;
};

}  // namespace edgestamp
