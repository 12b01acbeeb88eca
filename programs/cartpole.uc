// cartpole.uc — the CartPole environment as one neuron (the paper's Cp layer).
//
// Bit for bit the model ucc/fixedpoint/cartpole.py (design, scales and measured errors:
// docs/cartpole.md; equality tested in tests/baseline/test_cartpole_uc.py).
// gymnasium's CartPoleEnv step: Euler, tau 0.02 s, g 9.8, cart 1.0 kg, pole 0.1 kg,
// half-length 0.5 m, force +-10 N, with the paper's sin/cos approximations and 1/D by
// Newton's method.  State in Q12 (4096 = 1.0, SI units); intermediates in Q16, the
// denominator and its reciprocal in Q20.  Every product rounds to nearest (mulshr).
//
// Each gated step: step the physics with the action (> 0: push right, else left);
// on failure (|x| > 2.4 m or |theta| > 12 deg) send reward -1 and the *reset* state
// (the start of the next episode), else reward +1 and the new state.  The first
// gated step (fresh = 1), and a step with a spike on `restart`, only draw a start
// state and send it with reward 0.  With a spike on `hold` a failure sends the failed
// state instead and sets fresh, so the reset happens at the next gated step (what a
// gymnasium environment needs: the terminal observation, then reset()).
// Resets: four draws of the cc65 LCG X = (65793 X + 4282663) mod 2^23, each mapped to
// floor(409 X / 2^23) - 204, i.e. uniform on -204..204 (+-0.0498).

neuron cartpole

in  gate: 0..127                // a spike from gate neuron G0
in  action                      // the action relay: > 0 pushes right
in  restart: 0..127             // a spike starts a new episode (e.g. at a time limit)
in  hold: 0..127                // a spike this step: a failure sends the failed state
                                // and the new episode starts at the next gated step
out theta_out
out theta_dot_out
out reward_out                  // +1 balanced, -1 failed (the reset state follows), 0 first
out x_out
out x_dot_out

state x: -16384..16384 = 0      // cart position, Q12 m (|x| <= 4 m)
state x_dot: -65536..65536 = 0  // cart velocity, Q12 m/s (|x_dot| <= 16 m/s)
state theta: -2048..2048 = 0    // pole angle, Q12 rad (|theta| <= 0.5 rad)
state theta_dot: -65536..65536 = 0  // pole angular velocity, Q12 rad/s (<= 16 rad/s)
state seed: u23 = 1             // the LCG (net.yaml seeds it per agent)
state fresh: 0..1 = 1           // 1 until the first start state is drawn

const K_SIN = 64366             // round(0.98214 * 2^16): sin in Q16 from theta in Q12
const K_COS = 32352             // round(0.00012052 * 16 * 2^24): cos in Q16 from theta^2
const ONE16 = 65536
const K_FM = 595782             // round(10 / 1.1 * 2^16): F / M
const K_PM = 47663              // round(0.05 / 1.1 * 2^20): m_p l / M
const K_G = 642253              // round(9.8 * 2^16)
const K_D = 699051              // round(2/3 * 2^20): l * 4/3
const K_Y0 = 1677819            // round(2 / (D_min + D_max) * 2^20): Newton start
const TWO20 = 2097152           // 2.0 in Q20
const K_TAU = 335544            // round(0.02 * 2^24)
const X_LIM = 9830              // fail if |x| > 9830 (= x > 2.4 m)
const TH_LIM = 857              // fail if |theta| > 857 (= theta > 0.2094395 rad)
const X_MAX = 16384             // state saturation bounds (the declared ranges)
const V_MAX = 65536
const TH_MAX = 2048
const LCG_A = 65793
const LCG_C = 4282663

inline fn clamp(v, lo, hi) {
    return min(max(v, lo), hi)
}

inline fn lcg(s) {
    return zext(mod_add(mod_mul(s, LCG_A), LCG_C), 23)
}

inline fn reset_value(s) {
    return mulsh(s, 409, 23) - 204     // floor of a non-negative value: chosen
}

// Registers: 6 state + 6 temporaries (reward, a, c, temp, n, y) + at most 4 for the
// intermediate values of one statement; temporaries are reused when their value dies
// (the names in the comments say what each holds).
if gate > 0 {
    let reward = 0                  // 0: fresh start, then +1 / -1
    if fresh != 0 || restart > 0 {
        fresh = 0
    } else {
        let a = mulshr(theta, K_SIN, 12)                          // a = sin, Q16
        let c = ONE16 - mulshr(mulshr(theta, theta, 0), K_COS, 24)  // c = cos, Q16
        let temp = mulshr(mulshr(mulshr(theta_dot, theta_dot, 12), a, 12), K_PM, 20)
        if action > 0 {
            temp = temp + K_FM                                    // (F + m_p l thd^2 sin) / M
        } else {
            temp = temp - K_FM
        }
        let n = mulshr(a, K_G, 16) - mulshr(c, temp, 16)          // n = g sin - cos temp
        a = K_D - mulshr(mulshr(c, c, 16), K_PM, 16)              // a = D, Q20
        let y = K_Y0
        y = mulshr(y, TWO20 - mulshr(a, y, 20), 20)               // Newton step 1
        y = mulshr(y, TWO20 - mulshr(a, y, 20), 20)               // Newton step 2: y = 1/D
        n = mulshr(n, y, 20)                                      // n = theta_acc, Q16
        y = temp - mulshr(mulshr(n, c, 16), K_PM, 20)             // y = x_acc, Q16
        // Euler with the old velocities; each state saturates at its declared range
        // (never reached in an episode: x, theta are reset long before; the
        // velocities stay below 16 in magnitude), which lint can then prove
        x = clamp(x + mulshr(x_dot, K_TAU, 24), -X_MAX, X_MAX)
        x_dot = clamp(x_dot + mulshr(y, K_TAU, 28), -V_MAX, V_MAX)
        theta = clamp(theta + mulshr(theta_dot, K_TAU, 24), -TH_MAX, TH_MAX)
        theta_dot = clamp(theta_dot + mulshr(n, K_TAU, 28), -V_MAX, V_MAX)
        reward = 1
        if abs(x) > X_LIM || abs(theta) > TH_LIM {
            reward = -1
        }
    }
    if reward < 0 && hold > 0 {     // keep the failed state; reset next time
        fresh = 1
        reward = -2
    }
    if reward == 0 || reward == -1 {   // the first step or a failure: a new episode
        seed = lcg(seed)
        x = reset_value(seed)
        seed = lcg(seed)
        x_dot = reset_value(seed)
        seed = lcg(seed)
        theta = reset_value(seed)
        seed = lcg(seed)
        theta_dot = reset_value(seed)
    }
    send(theta_out, theta)
    send(theta_dot_out, theta_dot)
    send(reward_out, max(reward, -1))
    send(x_out, x)
    send(x_dot_out, x_dot)
}
end
