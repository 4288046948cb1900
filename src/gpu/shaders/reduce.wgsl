// Reductions over the cells of a state (src/gpu/reduce.rs): per workgroup of 256 cells the
// CFL wave bound max_k((|U| + c)/ΔX̂ + (|V| + c)/ΔY), c = √(g_n H) (the Y term in 2D only),
// the largest speed |U| and the sum of H, as a tree; a second pass reduces the partials the
// same way, one thread summing its share of them with Kahan's compensation. Dry cells
// (H ≤ H_DRY) count 0, as on the CPU (`solver::rp::wave_bound`).

struct Params {
    n: u32,
    two_d: u32,
    groups_x: u32,
    _pad: u32,
    gn: f32,
    inv_dxh: f32,
    inv_dy: f32,
    h_dry: f32,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> h: array<f32>;
@group(0) @binding(2) var<storage, read> qx: array<f32>;
@group(0) @binding(3) var<storage, read> qy: array<f32>;
@group(0) @binding(4) var<storage, read_write> partial: array<vec4<f32>>;

const WG: u32 = 256u;
var<workgroup> s_wave: array<f32, WG>;
var<workgroup> s_speed: array<f32, WG>;
var<workgroup> s_mass: array<f32, WG>;

fn tree(li: u32) {
    for (var off = WG / 2u; off > 0u; off = off >> 1u) {
        if (li < off) {
            s_wave[li] = max(s_wave[li], s_wave[li + off]);
            s_speed[li] = max(s_speed[li], s_speed[li + off]);
            s_mass[li] = s_mass[li] + s_mass[li + off];
        }
        workgroupBarrier();
    }
}

// The workgroup's largest wave speed and speed and its mass, from each thread's own (every
// thread of the group calls it: it holds barriers).
fn reduced(li: u32, wave: f32, speed: f32, mass: f32) -> vec4<f32> {
    s_wave[li] = wave;
    s_speed[li] = speed;
    s_mass[li] = mass;
    workgroupBarrier();
    tree(li);
    return vec4<f32>(s_wave[0], s_speed[0], s_mass[0], 0.0);
}

@compute @workgroup_size(256)
fn cells(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let g = wid.y * p.groups_x + wid.x;
    let k = g * WG + li;
    var wave = 0.0;
    var speed = 0.0;
    var mass = 0.0;
    if (k < p.n) {
        let hk = h[k];
        mass = hk;
        if (hk > p.h_dry) {
            let u = qx[k] / hk;
            var v = 0.0;
            if (p.two_d != 0u) {
                v = qy[k] / hk;
            }
            let c = sqrt(p.gn * hk);
            wave = (abs(u) + c) * p.inv_dxh;
            if (p.two_d != 0u) {
                wave = wave + (abs(v) + c) * p.inv_dy;
            }
            speed = sqrt(u * u + v * v);
        }
    }
    let r = reduced(li, wave, speed, mass);
    if (li == 0u) {
        partial[g] = r;
    }
}

// The partials of `cells` (p.n of them) into partial_out[0], one workgroup.
@group(0) @binding(5) var<storage, read_write> partial_out: array<vec4<f32>>;

@compute @workgroup_size(256)
fn partials(@builtin(local_invocation_index) li: u32) {
    var wave = 0.0;
    var speed = 0.0;
    var sum = 0.0;
    var comp = 0.0;
    for (var k = li; k < p.n; k = k + WG) {
        let q = partial[k];
        wave = max(wave, q.x);
        speed = max(speed, q.y);
        let y = q.z - comp;
        let t = sum + y;
        comp = (t - sum) - y;
        sum = t;
    }
    let r = reduced(li, wave, speed, sum);
    if (li == 0u) {
        partial_out[0] = r;
    }
}
