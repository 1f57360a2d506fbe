//! Feeds arbitrary bytes to the config parser: every input must parse and validate, or be
//! refused with an input error (exit code 2 in the binary); nothing may panic.

#![no_main]

use hmappo::settings::{InputError, Settings};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(e) = Settings::from_toml(text, "fuzz") {
        assert!(
            e.chain().any(|c| c.downcast_ref::<InputError>().is_some()),
            "not an input error: {e:#}"
        );
    }
});
