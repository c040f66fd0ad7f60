//! Fuzz target: the Pitot decoders never panic and return finite values or an error.
#![no_main]

use braver_io::airspeed::{EagleTreeLaw, EagleTreeMode, EagleTreeV3, Ms4525, ThirdPartyUnit};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(r) = Ms4525::default().decode(data) {
        assert!(r.dp_pa.is_finite() && r.ias_mps.is_finite());
    }
    let offset = data.first().map_or(1600, |&b| 1400 + b as u16);
    for mode in [
        EagleTreeMode::Raw {
            offset,
            law: EagleTreeLaw::Sqrt { k: 1.8 },
        },
        EagleTreeMode::Raw {
            offset,
            law: EagleTreeLaw::CountsArePascal,
        },
        EagleTreeMode::ThirdParty {
            unit: ThirdPartyUnit::Mph,
        },
    ] {
        if let Ok(r) = (EagleTreeV3 { mode }).decode(data.get(1..).unwrap_or(&[])) {
            assert!(r.dp_pa.is_finite() && r.ias_mps.is_finite() && r.ias_mps >= 0.0);
        }
    }
});
