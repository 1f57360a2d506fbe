//! The time a task takes: the four delays (Eqs. 8, 10–12), the phases of a selected AUV's slot
//! with its slice-by-slice upload, and cooperation efficiency η (Eq. 14).

/// Propagation delay d/v_u, s. Deviation: Eqs. 8 and 11 write v_u/d (units of 1/s).
pub fn propagation_delay_s(distance_m: f64, sound_speed_mps: f64) -> f64 {
    distance_m / sound_speed_mps
}

/// Dispatch delay T^d = d_{n,c}/v_u + d(t)/R_{c,n}, s (Eq. 8 corrected).
pub fn dispatch_delay_s(
    distance_m: f64,
    sound_speed_mps: f64,
    command_bits: f64,
    rate_bps: f64,
) -> f64 {
    propagation_delay_s(distance_m, sound_speed_mps) + command_bits / rate_bps
}

/// Move delay T^m = Δτ·min(τ*, T), s (Eq. 10 corrected): `arrival_slice` is τ*, the 1-based
/// slice at whose end the AUV was first within r_n of its sub-target; `None` if it never was.
pub fn move_delay_s(arrival_slice: Option<usize>, slice_s: f64, slices_per_slot: usize) -> f64 {
    slice_s
        * arrival_slice
            .unwrap_or(slices_per_slot)
            .min(slices_per_slot) as f64
}

/// Exploration delay T^e = 2π/ϖ, s, with ϖ the sonar's rotation rate in rad/s.
pub fn scan_delay_s(scan_rate_rad_per_s: f64) -> f64 {
    std::f64::consts::TAU / scan_rate_rad_per_s
}

/// Where one selected AUV stands in its slot (model notes §1.7b): it moves to its sub-target,
/// scans it holding station, uploads what it collected, and is then done.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskPhase {
    /// Flying to the sub-target (until within r_n of its centre).
    #[default]
    Moving,
    /// Scanning the sub-target, holding station.
    Scanning {
        /// Scan slices still to fly, the next one included (≥ 1).
        slices_left: usize,
    },
    /// Sending the collected data to the central AUV, one slice at a time.
    Uploading,
    /// Every bit delivered: the AUV neither transmits nor moves for the rest of the slot.
    Delivered,
}

impl TaskPhase {
    /// Index of the phase in the observation's one-hot block (moving, scanning, uploading,
    /// delivered).
    pub fn index(self) -> usize {
        match self {
            Self::Moving => 0,
            Self::Scanning { .. } => 1,
            Self::Uploading => 2,
            Self::Delivered => 3,
        }
    }
}

/// Whole slices a scan of `scan_s` seconds occupies, ⌈T^e/Δτ⌉ (at least 1).
pub fn scan_slices(scan_s: f64, slice_s: f64) -> usize {
    ((scan_s / slice_s).ceil() as usize).max(1)
}

/// What one upload slice delivers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UploadSlice {
    /// Bits delivered in the slice.
    pub bits: f64,
    /// Seconds of the slice spent transmitting data: Δτ while data remains after it, less in
    /// the slice that finishes the upload.
    pub active_s: f64,
}

/// One slice of the upload (Eq. 11 spread over slices, model notes §1.7b): at the rate R_{n,c}
/// of this slice's power and distance the AUV delivers min(remaining, R·Δτ) bits; the slice that
/// finishes the upload counts only the fraction remaining/R of Δτ. Deviation: the paper
/// evaluates T^up = D′/R once, at one power; here the power may change every slice and Eve hears
/// every one of them.
pub fn upload_slice(remaining_bits: f64, rate_bps: f64, slice_s: f64) -> UploadSlice {
    if remaining_bits <= 0.0 {
        return UploadSlice::default();
    }
    let capacity = rate_bps * slice_s;
    if capacity >= remaining_bits {
        UploadSlice {
            bits: remaining_bits,
            active_s: remaining_bits / rate_bps,
        }
    } else {
        UploadSlice {
            bits: capacity.max(0.0),
            active_s: slice_s,
        }
    }
}

/// T_task = max over the selected AUVs of T_n, s (Eq. 12; the paper's T_m^d is read T_n^d and
/// the max runs over selected AUVs only). T_n = T^d + T^m + T^e + T^up for an AUV that
/// delivered, T^d + Δτ·T for one that did not (§1.7b). 0 for an empty team.
pub fn task_time_s(per_auv_total_s: impl IntoIterator<Item = f64>) -> f64 {
    per_auv_total_s.into_iter().fold(0.0, f64::max)
}

/// Cooperation efficiency η = ς / T_task, 1/s (Eq. 14). 0 when T_task is 0.
pub fn efficiency_per_s(coverage: f64, task_time_s: f64) -> f64 {
    if task_time_s > 0.0 {
        coverage / task_time_s
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Model notes §3.4: T^d = 0.077 s at 100 m with 8 kbit at 1 W.
    #[test]
    fn delays() {
        let rate = crate::acoustics::link::shannon_rate_bps(
            1e7,
            crate::acoustics::link::snr(
                1.0,
                crate::acoustics::propagation::path_loss(100.0, 30.0, 1.5),
                0.015_397_5,
            ),
        );
        let td = dispatch_delay_s(100.0, 1500.0, 8000.0, rate);
        assert!((td - 0.077).abs() < 1e-3, "{td}");
        assert_eq!(move_delay_s(Some(17), 2.0, 100), 34.0);
        assert_eq!(move_delay_s(None, 2.0, 100), 200.0);
        assert!((scan_delay_s(0.2 * std::f64::consts::PI) - 10.0).abs() < 1e-12);
        assert_eq!(task_time_s([3.0, 9.0, 4.0]), 9.0);
        assert_eq!(efficiency_per_s(0.3, 60.0), 0.005);
        assert_eq!(efficiency_per_s(0.3, 0.0), 0.0);
    }

    // 7.757e6 bit at 1.4710 Mbit/s: slices 1 and 2 carry 2.942e6 each (the whole 2 s), slice 3
    // the last 1.873e6 in 1.2733 s: 5.2733 s in all, as D′/R.
    #[test]
    fn upload_runs_over_slices_and_the_last_is_partial() {
        let (bits, rate) = (7.757e6, 1.4710e6);
        let mut left = bits;
        let mut active = Vec::new();
        while left > 0.0 {
            let u = upload_slice(left, rate, 2.0);
            left -= u.bits;
            active.push(u.active_s);
        }
        assert_eq!(active.len(), 3);
        assert_eq!(&active[..2], &[2.0, 2.0]);
        assert!((active[2] - 1.273_283).abs() < 1e-5, "{}", active[2]);
        assert!((active.iter().sum::<f64>() - bits / rate).abs() < 1e-9);
        assert_eq!(upload_slice(0.0, rate, 2.0), UploadSlice::default());
        // No rate: the whole slice transmits and nothing arrives.
        assert_eq!(
            upload_slice(5.0, 0.0, 2.0),
            UploadSlice {
                bits: 0.0,
                active_s: 2.0
            }
        );
    }

    #[test]
    fn scan_takes_whole_slices() {
        assert_eq!(scan_slices(10.0, 2.0), 5);
        assert_eq!(scan_slices(9.0, 2.0), 5);
        assert_eq!(scan_slices(0.5, 2.0), 1);
    }
}
