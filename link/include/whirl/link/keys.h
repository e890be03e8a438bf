#pragma once
/// @file Who may command the robot (docs/robot-link.md, "Keys"): ZeroMQ CURVE key pairs in the
/// certificate files pyzmq's zmq.auth reads and writes, so the bridge on the Stretch (Python) and
/// `whirl sim serve` use the same folders.
///
/// A keys folder made by `whirl link keygen --out DIR`:
///   DIR/robot.key, DIR/robot.key_secret        the robot's pair (the robot side reads the secret)
///   DIR/learner.key, DIR/learner.key_secret    the learner's pair (the client reads the secret)
///   DIR/authorized_clients/learner.key         the client keys the robot accepts (any *.key here)
/// The robot needs DIR/robot.key_secret and DIR/authorized_clients/; the learner needs
/// DIR/learner.key_secret and DIR/robot.key. Copy only those to each machine.

#include <filesystem>
#include <string>
#include <vector>

namespace whirl::link {

/// A CURVE key pair, each key in Z85 (40 characters).
struct CurveKeyPair {
  std::string public_z85;
  std::string secret_z85;  // empty for a public certificate
};

/// A new pair (libsodium through ZeroMQ); throws std::runtime_error when ZeroMQ lacks CURVE.
CurveKeyPair GenerateKeyPair();

/// Writes `base`.key (public) and `base`.key_secret (both keys, mode 0600), in zmq.auth's format.
void WriteCertificates(const std::filesystem::path& base, const CurveKeyPair& pair);

/// Reads a certificate: the public key, and the secret key when `need_secret`. Throws
/// std::invalid_argument naming the file when it is missing, malformed or lacks a key.
CurveKeyPair ReadCertificate(const std::filesystem::path& file, bool need_secret);

/// The public keys of every *.key file in `dir` (sorted by file name); throws naming the folder
/// when it does not exist or holds none, and naming a file that is malformed.
std::vector<std::string> ReadAuthorizedKeys(const std::filesystem::path& dir);

/// `whirl link keygen`: a robot pair, a learner pair and authorized_clients/learner.key in `dir`.
/// Throws std::invalid_argument when `dir` already holds keys (they are never overwritten).
void MakeKeysFolder(const std::filesystem::path& dir);

}  // namespace whirl::link
