use waverider::analysis::trim;
use waverider::model::{Params, Vehicle, gas};
fn main() {
    let mut p = Params::default();
    p.x_cg = -16.109; p.m = 2011.0; p.I_yy = 486297.0;
    let flex = Vehicle::new(p.clone()).unwrap();
    let mut h = 23000.0;
    while h >= 21000.0 {
        match trim(&flex, 8.2147, h) {
            Ok(t) => { let (_, i) = flex.evaluate(&t.x, &t.u).unwrap();
              println!("{h} alpha {:.4} phi {:.4} de {:.4} de_eff {:.4} dcs {:.4} thmax {:.4}", t.x[1], t.u[0], t.u[1], i.de_eff, t.x[1]+i.de_eff, gas::theta_max(i.M_inf)); }
            Err(e) => println!("{h} {e}"),
        }
        h -= 100.0;
    }
}
