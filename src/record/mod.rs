//! Recording: protobuf channels written to MCAP.
