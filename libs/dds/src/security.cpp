#include "pkm/dds/security.hpp"

#include <fnmatch.h>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cctype>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <vector>

#include "pkm/dds/participant.hpp"

namespace pkm::dds {

namespace {

namespace fs = std::filesystem;

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

// The reason OpenSSL gives for its last error (and its queue emptied), or `fallback`.
std::string sslReason(const char* fallback) {
  const unsigned long e = ERR_peek_last_error();
  const char* r = e != 0 ? ERR_reason_error_string(e) : nullptr;
  ERR_clear_error();
  return r != nullptr ? r : fallback;
}

// Never a password prompt on the terminal (a hang): an encrypted key is an error.
int noPassword(char*, int, int, void*) {
  return 0;
}

void requireFile(const std::string& file, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw DdsError(file + ": not found (" + what + ")");
  }
}

BioPtr openFile(const std::string& file) {
  BioPtr bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) throw DdsError(file + ": cannot be read (" + sslReason("open failed") + ")");
  return bio;
}

X509Ptr loadCertificate(const std::string& file, const char* what) {
  requireFile(file, what);
  BioPtr bio = openFile(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, noPassword, nullptr));
  if (!cert) {
    throw DdsError(file + ": not a PEM X.509 certificate (" + what + "; " +
                   sslReason("no certificate") + ")");
  }
  return cert;
}

std::string asn1Time(const ASN1_TIME* t) {
  BioPtr mem(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(mem.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

void requireValidNow(const X509* cert, const std::string& file) {
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) >= 0) {
    throw DdsError(file + ": certificate not yet valid (valid from " +
                   asn1Time(X509_get0_notBefore(cert)) + ")");
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) <= 0) {
    throw DdsError(file + ": certificate expired (valid until " +
                   asn1Time(X509_get0_notAfter(cert)) + ")");
  }
}

StorePtr storeOf(X509* ca) {
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) {
    throw DdsError("OpenSSL: cannot make a certificate store (" + sslReason("") + ")");
  }
  return store;
}

// The signed content of an S/MIME document whose signature verifies against `ca`.
std::string verifiedSmime(const std::string& file, X509* ca, const std::string& ca_file,
                          const char* what) {
  requireFile(file, what);
  BioPtr in = openFile(file);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) {
    throw DdsError(file + ": not an S/MIME signed document (" + what + "; " +
                   sslReason("unreadable") + ")");
  }
  StorePtr store = storeOf(ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    throw DdsError(file + ": S/MIME signature does not verify against the permissions CA " +
                   ca_file + " (" + sslReason("verify failed") + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// "CN = x , O=pkm" -> "cn=x,o=pkm": spaces around separators dropped, attribute types lower.
std::string normalizeSubject(const std::string& s) {
  std::string out;
  bool in_type = true;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      // keep a space only inside a value, between two non-separators
      const bool prev_sep = out.empty() || out.back() == ',' || out.back() == '=';
      std::size_t j = i;
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j])) != 0) ++j;
      const bool next_sep = j >= s.size() || s[j] == ',' || s[j] == '=';
      if (!prev_sep && !next_sep) out += ' ';
      i = j - 1;
      continue;
    }
    if (c == '=') in_type = false;
    if (c == ',') in_type = true;
    out += in_type ? static_cast<char>(std::tolower(static_cast<unsigned char>(c))) : c;
  }
  return out;
}

// The text of every <tag ...>...</tag> inside `xml` (attributes skipped; no nesting of tag).
std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag;
  const std::string close = "</" + tag + ">";
  std::size_t pos = 0;
  while ((pos = xml.find(open, pos)) != std::string::npos) {
    const std::size_t after = pos + open.size();
    if (after >= xml.size() ||
        (xml[after] != '>' && xml[after] != ' ' && xml[after] != '\t' && xml[after] != '\n')) {
      pos = after;  // a longer tag name (<grants>)
      continue;
    }
    const std::size_t begin = xml.find('>', after);
    if (begin == std::string::npos) break;
    const std::size_t end = xml.find(close, begin + 1);
    if (end == std::string::npos) break;
    out.push_back(xml.substr(begin + 1, end - begin - 1));
    pos = end + close.size();
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

// The grant of `subject` in the permissions text: must exist and be valid now.
void requireGrant(const std::string& permissions, const std::string& file,
                  const std::string& subject, const std::string& identity) {
  const std::string want = normalizeSubject(subject);
  for (const std::string& grant : elements(permissions, "grant")) {
    const auto names = elements(grant, "subject_name");
    if (names.empty() || normalizeSubject(trim(names.front())) != want) continue;
    const auto nb = elements(grant, "not_before");
    const auto na = elements(grant, "not_after");
    const std::string now = utcNow();
    // ISO 8601 UTC times compare as strings (the 19 characters YYYY-MM-DDTHH:MM:SS).
    if (!nb.empty() && trim(nb.front()).substr(0, 19) > now) {
      throw DdsError(file + ": the grant of '" + subject + "' is not yet valid (not_before " +
                     trim(nb.front()) + ")");
    }
    if (!na.empty() && trim(na.front()).substr(0, 19) < now) {
      throw DdsError(file + ": the grant of '" + subject + "' expired (not_after " +
                     trim(na.front()) + ")");
    }
    return;
  }
  throw DdsError(file + ": no grant for subject '" + subject + "' (identity '" + identity +
                 "'; make-pki.sh DIR regenerates it for every identity in DIR)");
}

std::string subjectOf(const X509* cert) {
  BioPtr mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0,
                     XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace

SecurityFiles securityFiles(const std::string& dir, const std::string& identity) {
  std::error_code ec;
  fs::path d = fs::absolute(dir, ec);
  if (ec) d = dir;
  SecurityFiles f;
  f.dir = d.string();
  f.identity = identity;
  f.identity_ca = (d / "identity_ca.pem").string();
  f.permissions_ca = (d / "permissions_ca.pem").string();
  f.governance = (d / "governance.p7s").string();
  f.permissions = (d / "permissions.p7s").string();
  f.certificate = (d / "identities" / identity / "cert.pem").string();
  f.private_key = (d / "identities" / identity / "key.pem").string();
  return f;
}

std::string certificateSubject(const std::string& certificate_file) {
  return subjectOf(loadCertificate(certificate_file, "identity certificate").get());
}

void checkSecurityFiles(const SecurityFiles& f) {
  std::error_code ec;
  if (!fs::is_directory(f.dir, ec)) {
    throw DdsError(f.dir + ": DDS Security directory not found (make it with make-pki.sh)");
  }
  if (f.identity.empty() || f.identity.find('/') != std::string::npos || f.identity[0] == '.') {
    throw DdsError("--identity '" + f.identity + "' is not an identity name");
  }
  if (!fs::is_directory(fs::path(f.certificate).parent_path(), ec)) {
    throw DdsError(fs::path(f.certificate).parent_path().string() + ": no identity '" + f.identity +
                   "' in " + f.dir +
                   " (make-pki.sh DIR --operator NAME adds an operator identity)");
  }
  const X509Ptr identity_ca = loadCertificate(f.identity_ca, "identity CA");
  requireValidNow(identity_ca.get(), f.identity_ca);
  const X509Ptr permissions_ca = loadCertificate(f.permissions_ca, "permissions CA");
  requireValidNow(permissions_ca.get(), f.permissions_ca);

  const X509Ptr cert = loadCertificate(f.certificate, "identity certificate");
  requireValidNow(cert.get(), f.certificate);
  {
    StorePtr store = storeOf(identity_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
      throw DdsError("OpenSSL: cannot verify " + f.certificate + " (" + sslReason("") + ")");
    }
    if (X509_verify_cert(ctx.get()) != 1) {
      throw DdsError(f.certificate + ": not signed by the identity CA " + f.identity_ca + " (" +
                     X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
    }
  }
  requireFile(f.private_key, "private key");
  {
    BioPtr bio = openFile(f.private_key);
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, noPassword, nullptr));
    if (!key) {
      throw DdsError(f.private_key + ": not an unencrypted PEM private key (" +
                     sslReason("unreadable") + ")");
    }
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      throw DdsError(f.private_key + ": private key does not match the certificate " +
                     f.certificate);
    }
  }
  verifiedSmime(f.governance, permissions_ca.get(), f.permissions_ca, "governance");
  const std::string permissions =
      verifiedSmime(f.permissions, permissions_ca.get(), f.permissions_ca, "permissions");
  requireGrant(permissions, f.permissions, subjectOf(cert.get()), f.identity);
}

bool mayPublish(const SecurityFiles& f, const std::string& topic) {
  const X509Ptr permissions_ca = loadCertificate(f.permissions_ca, "permissions CA");
  const std::string permissions =
      verifiedSmime(f.permissions, permissions_ca.get(), f.permissions_ca, "permissions");
  const std::string want =
      normalizeSubject(subjectOf(loadCertificate(f.certificate, "identity certificate").get()));
  for (const std::string& grant : elements(permissions, "grant")) {
    const auto names = elements(grant, "subject_name");
    if (names.empty() || normalizeSubject(trim(names.front())) != want) continue;
    if (!elements(grant, "deny_rule").empty()) return true;  // rule order: Fast DDS decides
    for (const std::string& rule : elements(grant, "allow_rule")) {
      for (const std::string& pub : elements(rule, "publish")) {
        for (const std::string& pattern : elements(pub, "topic")) {
          if (fnmatch(trim(pattern).c_str(), topic.c_str(), 0) == 0) return true;
        }
      }
    }
    return false;
  }
  return false;  // no grant: checkSecurityFiles refuses the identity before this matters
}

std::string defaultSecurityDir() {
  const char* env = std::getenv("PKM_SECURITY");
  return env != nullptr ? env : "";
}

std::string defaultIdentity() {
  const char* env = std::getenv("PKM_IDENTITY");
  return env != nullptr ? env : "";
}

}  // namespace pkm::dds
