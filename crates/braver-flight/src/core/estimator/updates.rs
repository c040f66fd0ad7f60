//! The measurement updates: the GPS position and velocity against the delayed state, the
//! Pitot's air velocity, the barometer's altitude.

use super::*;

impl Estimator {
    /// The nominal position and velocity `latency` before `t_ns` (the present ones if the ring
    /// does not reach so far back).
    fn delayed(&self, t_ns: u64) -> (Vector3<f64>, Vector3<f64>) {
        let want = t_ns.saturating_sub((self.config.gps_latency_s * 1e9).round() as u64);
        let mut best = (self.pos_ned_m, self.vel_ned_mps);
        for k in 1..=self.history_len {
            let h = self.history[(self.history_next + HISTORY - k) % HISTORY];
            best = (h.1, h.2);
            if h.0 <= want {
                break;
            }
        }
        best
    }

    /// Fuses a GPS fix that arrived at `t_ns`.
    pub fn update_gps(&mut self, t_ns: u64, fix: &GpsFix) -> GpsOutcome {
        let finite = fix
            .pos_ned_m
            .iter()
            .chain(fix.vel_ned_mps.iter())
            .all(|x| x.is_finite())
            && [fix.h_acc_m, fix.v_acc_m, fix.s_acc_mps]
                .iter()
                .all(|x| x.is_finite() && *x >= 0.0);
        if !finite {
            self.counters.gps_rejected += 1;
            return GpsOutcome::Rejected { nis: f64::NAN };
        }
        if !self.initialised {
            self.start_on(fix, false);
            self.counters.gps_fused += 1;
            return GpsOutcome::Initialised;
        }
        let (p_then, v_then) = self.delayed(t_ns);
        let white = self.white_sigma(fix);
        let nu_p = fix.pos_ned_m - (p_then + self.gps_bias_m);
        let mut h = SMatrix::<f64, 3, N>::zeros();
        for k in 0..3 {
            h[(k, idx::POS + k)] = 1.0;
            h[(k, idx::GPS_BIAS + k)] = 1.0;
        }
        let r = white.component_mul(&white);
        let (nis, used) = self.update(&nu_p, &h, &r, self.config.gps_gate_chi2);
        self.innovations.gps_pos_m = nu_p.into();
        self.innovations.gps_pos_nis = nis;
        if used {
            self.rejected_since_ns = None;
        } else {
            self.counters.gps_rejected += 1;
            let since = *self.rejected_since_ns.get_or_insert(t_ns);
            if t_ns.saturating_sub(since) as f64 / 1e9 >= self.config.reset_after_s {
                let before = self.pos_ned_m;
                self.start_on(fix, true);
                self.rejected_since_ns = None;
                self.counters.resets += 1;
                return GpsOutcome::Reset {
                    jump_m: (self.pos_ned_m - before).norm(),
                };
            }
        }
        // The velocity is a measurement of its own (Doppler): a position glitch does not
        // take it with it.
        let nu_v = fix.vel_ned_mps - v_then;
        let mut hv = SMatrix::<f64, 3, N>::zeros();
        for k in 0..3 {
            hv[(k, idx::VEL + k)] = 1.0;
        }
        let s2 = fix.s_acc_mps.max(0.05).powi(2);
        let (_, vel_used) = self.update(
            &nu_v,
            &hv,
            &SVector::<f64, 3>::repeat(s2),
            self.config.gps_gate_chi2,
        );
        self.innovations.gps_vel_mps = nu_v.into();
        if !vel_used {
            self.counters.gps_vel_rejected += 1;
        }
        if !used {
            return GpsOutcome::Rejected { nis };
        }
        self.counters.gps_fused += 1;
        GpsOutcome::Fused
    }

    /// Fuses the Pitot's airspeed (the sensor's true airspeed, m/s) with the airframe's small
    /// sideslip: two measurements of the air velocity a = v − w (w horizontal), its magnitude
    /// |a| = k V_pitot and its body sideslip a_y / a_x = 0 with σ `sideslip_sigma_rad` (a
    /// synthetic measurement: the direction the airframe flies through the air, which carries
    /// the heading in turns and gives dead reckoning from airspeed, heading and wind when the
    /// GPS is lost). The angle of attack is left free: the air velocity's component along the
    /// body z axis is not measured, so a bank does not turn α into a heading error. Returns
    /// whether it was used.
    pub fn update_airspeed(&mut self, airspeed_mps: f64) -> bool {
        if !self.initialised || !airspeed_mps.is_finite() || airspeed_mps < 1.0 {
            return false;
        }
        let Some((nu, h)) = self.air_innovation(airspeed_mps) else {
            self.counters.pitot_rejected += 1;
            return false;
        };
        let noise = Vector2::new(
            self.config.air_velocity_sigma_mps.powi(2),
            self.config.sideslip_sigma_rad.powi(2),
        );
        let (nis, used) = self.update(&nu, &h, &noise, self.config.air_gate_chi2);
        self.innovations.airspeed_mps = nu.x;
        self.innovations.sideslip_rad = nu.y;
        self.innovations.air_nis = nis;
        if used {
            self.counters.pitot_fused += 1;
        } else {
            self.counters.pitot_rejected += 1;
        }
        used
    }

    /// The Pitot update's innovation ν = −h(x) and Jacobian H = ∂h/∂δx of h(x) = (|a| − k V,
    /// a_y / a_x), a = v − w in body axes; `None` when the airplane flies nearly sideways or
    /// backwards through the air (a filter far off before its first fixes settle), where the
    /// sideslip's linearisation means nothing.
    pub(super) fn air_innovation(
        &self,
        airspeed_mps: f64,
    ) -> Option<(Vector2<f64>, SMatrix<f64, 2, N>)> {
        let r = self.attitude();
        let a = Vector3::new(
            self.vel_ned_mps.x - self.wind_ne_mps.x,
            self.vel_ned_mps.y - self.wind_ne_mps.y,
            self.vel_ned_mps.z,
        );
        let speed = a.norm();
        let rt = r.inverse().into_inner();
        let u = rt * a;
        if speed < 1.0 || u.x < 0.5 * speed {
            return None;
        }
        let beta = u.y / u.x;
        let nu = Vector2::new(self.pitot_scale * airspeed_mps - speed, -beta);
        // ∂u/∂δε: R' = (I + [δε]×) R, so u' = Rᵀ (a − δε × a) = u + Rᵀ [a]× δε.
        let du_datt = rt * skew(&a);
        let mut h = SMatrix::<f64, 2, N>::zeros();
        for i in 0..3 {
            h[(0, idx::VEL + i)] = a[i] / speed;
            h[(1, idx::VEL + i)] = (rt[(1, i)] - beta * rt[(0, i)]) / u.x;
            h[(1, idx::ATT + i)] = (du_datt[(1, i)] - beta * du_datt[(0, i)]) / u.x;
        }
        for i in 0..2 {
            h[(0, idx::WIND + i)] = -h[(0, idx::VEL + i)];
            h[(1, idx::WIND + i)] = -h[(1, idx::VEL + i)];
        }
        h[(0, idx::PITOT_SCALE)] = -airspeed_mps;
        Some((nu, h))
    }

    /// Fuses the barometer's altitude above home, m (h = −p_D + b). Returns whether it was
    /// used; a gated one is counted.
    pub fn update_baro(&mut self, altitude_m: f64) -> bool {
        if !self.initialised || !altitude_m.is_finite() {
            return false;
        }
        let nu = SVector::<f64, 1>::new(altitude_m - (-self.pos_ned_m.z + self.baro_bias_m));
        let mut h = SMatrix::<f64, 1, N>::zeros();
        h[(0, idx::POS + 2)] = -1.0;
        h[(0, idx::BARO_BIAS)] = 1.0;
        let r = SVector::<f64, 1>::new(self.config.baro_noise_m.powi(2));
        let (nis, used) = self.update(&nu, &h, &r, self.config.baro_gate_chi2);
        self.innovations.baro_m = nu[0];
        self.innovations.baro_nis = nis;
        if used {
            self.counters.baro_fused += 1;
        } else {
            self.counters.baro_rejected += 1;
        }
        used
    }

    /// The normalised innovation squared a barometer altitude would have, without fusing it
    /// (the health check's test of a barometer it has stopped trusting).
    pub fn baro_nis(&self, altitude_m: f64) -> f64 {
        let nu = altitude_m - (-self.pos_ned_m.z + self.baro_bias_m);
        let (z, b) = (idx::POS + 2, idx::BARO_BIAS);
        let s = self.p[(z, z)] - 2.0 * self.p[(z, b)]
            + self.p[(b, b)]
            + self.config.baro_noise_m.powi(2);
        nu * nu / s
    }

    /// Re-anchors the barometer's bias on the present altitude estimate (after the
    /// barometer recovers from a fault): b̂ = h_baro − ĥ, whose error is the altitude's error
    /// plus the measurement's, so its covariance row is the altitude's.
    pub fn reanchor_baro(&mut self, altitude_m: f64) {
        if !self.initialised || !altitude_m.is_finite() {
            return;
        }
        self.baro_bias_m = altitude_m + self.pos_ned_m.z;
        let (z, b) = (idx::POS + 2, idx::BARO_BIAS);
        for j in 0..N {
            // δb = δp_D + v: cov(δb, δx) = cov(δp_D, δx).
            let v = self.p[(z, j)];
            self.p[(b, j)] = v;
            self.p[(j, b)] = v;
        }
        self.p[(b, b)] = self.p[(z, z)] + self.config.baro_noise_m.powi(2);
    }
}
