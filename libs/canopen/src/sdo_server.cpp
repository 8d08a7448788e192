#include "pkm/canopen/sdo_server.hpp"

#include <algorithm>
#include <cstring>

#include "pkm/canopen/cob_id.hpp"

namespace pkm::canopen {

Frame SdoServer::abortWith(std::uint32_t code) {
  ++aborts_;
  phase_ = Phase::kIdle;
  return sdoAbort(sdoTxCobId(node_), index_, sub_, code);
}

bool SdoServer::onRequest(const Frame& request, std::int64_t now_ns, Frame& response) {
  if (request.remote() || request.error() || request.extended() ||
      request.cobId() != sdoRxCobId(node_)) {
    return false;
  }
  int node = 0;
  SdoMessage m;
  const DecodeStatus st = decodeSdoRequest(request, node, m);
  if (st == DecodeStatus::kWrongLength || st == DecodeStatus::kBadValue) {
    index_ = 0;
    sub_ = 0;
    response = abortWith(sdo_abort::kCommand);
    return true;
  }
  if (st != DecodeStatus::kOk) return false;
  switch (m.kind) {
    case SdoKind::kAbort:
      phase_ = Phase::kIdle;  // the client gave up; nothing to answer
      return false;
    case SdoKind::kBlock:
      index_ = m.index;
      sub_ = m.sub;
      response = abortWith(sdo_abort::kCommand);
      return true;
    case SdoKind::kInitiateDownload: {
      index_ = m.index;
      sub_ = m.sub;
      phase_ = Phase::kIdle;
      if (m.expedited) {
        // e = 1, s = 0 (CiA 301 7.2.4.3.3): "unspecified number of bytes"; the decoder gives
        // all 4, and the object's own size says how many of them count.
        std::size_t length = m.length;
        if (!m.size_indicated) {
          const OdEntry* e = od_->find(m.index, m.sub);
          if (e != nullptr && e->type != DataType::kVisibleString && sizeOf(e->type) <= 4) {
            length = sizeOf(e->type);
          }
        }
        const std::uint32_t code = od_->write(m.index, m.sub, m.data.data(), length);
        response = code != 0 ? abortWith(code) : sdoDownloadResponse(node_, m.index, m.sub);
        return true;
      }
      const OdEntry* e = od_->find(m.index, m.sub);
      if (e == nullptr) {
        response =
            abortWith(od_->hasIndex(m.index) ? sdo_abort::kNoSubIndex : sdo_abort::kNoObject);
        return true;
      }
      if (e->access == Access::kRo || e->access == Access::kConst) {
        response = abortWith(sdo_abort::kReadOnly);
        return true;
      }
      if (m.size_indicated && m.size > kCapacity) {
        response = abortWith(sdo_abort::kOutOfMemory);
        return true;
      }
      phase_ = Phase::kDownload;
      toggle_ = false;
      size_ = 0;
      size_known_ = m.size_indicated;
      expected_ = m.size;
      deadline_ = now_ns + timeout_ns_;
      response = sdoDownloadResponse(node_, m.index, m.sub);
      return true;
    }
    case SdoKind::kDownloadSegment: {
      if (phase_ != Phase::kDownload) {
        response = abortWith(sdo_abort::kCommand);
        return true;
      }
      if (m.toggle != toggle_) {
        response = abortWith(sdo_abort::kToggleBit);
        return true;
      }
      if (size_ + m.length > kCapacity || (size_known_ && size_ + m.length > expected_)) {
        response = abortWith(sdo_abort::kLengthTooHigh);
        return true;
      }
      std::memcpy(buf_.data() + size_, m.data.data(), m.length);
      size_ += m.length;
      deadline_ = now_ns + timeout_ns_;
      if (m.last) {
        if (size_known_ && size_ != expected_) {
          response = abortWith(sdo_abort::kLength);
          return true;
        }
        const std::uint32_t code = od_->write(index_, sub_, buf_.data(), size_);
        if (code != 0) {
          response = abortWith(code);
          return true;
        }
        phase_ = Phase::kIdle;
      }
      response = sdoDownloadSegmentResponse(node_, m.toggle);
      toggle_ = !toggle_;
      return true;
    }
    case SdoKind::kInitiateUpload: {
      index_ = m.index;
      sub_ = m.sub;
      phase_ = Phase::kIdle;
      std::size_t length = 0;
      const std::uint32_t code = od_->read(m.index, m.sub, buf_.data(), kCapacity, length);
      if (code != 0) {
        response = abortWith(code);
        return true;
      }
      if (length >= 1 && length <= 4) {
        response = sdoUploadExpeditedResponse(node_, m.index, m.sub, buf_.data(),
                                              static_cast<std::uint8_t>(length));
        return true;
      }
      phase_ = Phase::kUpload;
      size_ = length;
      offset_ = 0;
      toggle_ = false;
      deadline_ = now_ns + timeout_ns_;
      response =
          sdoUploadInitiateResponse(node_, m.index, m.sub, static_cast<std::uint32_t>(length));
      return true;
    }
    case SdoKind::kUploadSegment: {
      if (phase_ != Phase::kUpload) {
        response = abortWith(sdo_abort::kCommand);
        return true;
      }
      if (m.toggle != toggle_) {
        response = abortWith(sdo_abort::kToggleBit);
        return true;
      }
      const std::size_t n = std::min<std::size_t>(7, size_ - offset_);
      const bool last = offset_ + n == size_;
      response = sdoUploadSegment(node_, toggle_, buf_.data() + offset_,
                                  static_cast<std::uint8_t>(n), last);
      offset_ += n;
      toggle_ = !toggle_;
      deadline_ = now_ns + timeout_ns_;
      if (last) phase_ = Phase::kIdle;
      return true;
    }
  }
  return false;
}

bool SdoServer::poll(std::int64_t now_ns, Frame& abort) {
  if (phase_ == Phase::kIdle || now_ns < deadline_) return false;
  abort = abortWith(sdo_abort::kTimeout);
  return true;
}

}  // namespace pkm::canopen
