//! Any bytes as a primitive database file: a typed error or a database, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::codec::primitives::Database;

fuzz_target!(|data: &[u8]| {
    if let Ok(database) = Database::from_bytes(data) {
        // Whatever parses must re-encode to a file that parses to the same database.
        let again = Database::from_bytes(&database.to_bytes()).expect("re-encoded database parses");
        assert_eq!(again.joints, database.joints);
    }
});
