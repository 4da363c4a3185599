// DCMTK logs every association and message at INFO through its own logger (oflog). Our own log lines (spdlog, on
// stderr) say what matters; DCMTK keeps only its warnings and errors, on stderr.
#pragma once

#include <dcmtk/config/osconfig.h>
#include <dcmtk/oflog/oflog.h>

#include <mutex>

namespace fdvr::dicomnet {

inline void quiet_dcmtk_logs() {
  static std::once_flag once;
  std::call_once(once, [] { OFLog::configure(OFLogger::WARN_LOG_LEVEL); });
}

}  // namespace fdvr::dicomnet
