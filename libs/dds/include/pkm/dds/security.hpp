#pragma once
// DDS Security (Fast DDS's builtin plugins PKI-DH, Access-Permissions, AES-GCM-GMAC) from a
// directory made by deploy/security/make-pki.sh, and the checks that turn a bad file into one
// clear line before Fast DDS sees it.

#include <string>

namespace pkm::dds {

/// The files of one identity in a make-pki.sh directory (absolute paths).
struct SecurityFiles {
  std::string dir;
  std::string identity;
  std::string identity_ca;     ///< DIR/identity_ca.pem
  std::string permissions_ca;  ///< DIR/permissions_ca.pem
  std::string governance;      ///< DIR/governance.p7s (S/MIME, signed by the permissions CA)
  std::string permissions;     ///< DIR/permissions.p7s (S/MIME, signed by the permissions CA)
  std::string certificate;     ///< DIR/identities/NAME/cert.pem (signed by the identity CA)
  std::string private_key;     ///< DIR/identities/NAME/key.pem
};

/// The file names of identity `identity` in `dir` (nothing is read).
SecurityFiles securityFiles(const std::string& dir, const std::string& identity);

/// Checks the files with OpenSSL as Fast DDS will use them: every file there; the
/// certificates PEM and valid now (not before notBefore, not after notAfter); the identity
/// certificate signed by the identity CA and matching the private key; governance and
/// permissions S/MIME documents whose signature verifies against the permissions CA; a grant
/// in permissions whose subject_name is the certificate's subject and whose validity holds.
/// Throws DdsError with one line "FILE: reason" on the first failure.
void checkSecurityFiles(const SecurityFiles& files);

/// Whether the grant of the identity's certificate subject in the permissions document allows
/// publishing `topic` (its allow rules' <publish> topic expressions, fnmatch patterns as DDS
/// Security's; default DENY). A grant with deny rules is left to Fast DDS (true). For a tool
/// that can do without a writer it may not have (a read-only monitor's readiness check),
/// instead of asking Fast DDS and having it log a security error. Throws DdsError as
/// checkSecurityFiles does when the files are bad.
bool mayPublish(const SecurityFiles& files, const std::string& topic);

/// $PKM_SECURITY, else "" (security off).
std::string defaultSecurityDir();
/// $PKM_IDENTITY, else "".
std::string defaultIdentity();

/// The certificate's subject as Fast DDS's permissions compare it (RFC 2253, "CN=x,O=pkm").
std::string certificateSubject(const std::string& certificate_file);

}  // namespace pkm::dds
