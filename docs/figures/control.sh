#!/bin/sh
# Regenerates every figure of docs/control.md (Kurdila & Ben-Tzvi, Dynamics and Control of Robotic Systems,
# ch. 6, Examples 6.6-6.10, on robots/kurdila_spherical_rrp.yaml). Run from the repository root:
#   sh docs/figures/control.sh      (needs: pip install -e ".[plot]"; a few minutes)
set -e
R=robots/kurdila_spherical_rrp.yaml
F=docs/figures
SINE="sine:-1/16,-1,-1/4:4,1,2:0,0,1"

# Example 6.6: exact computed torque, setpoint q_d = (1, 1, 1), (g0, g1) = (1,1), (5,5), (10,10), (100,100)
eomgen control $R --controller computed-torque --g0 1,5,10,100 --g1 1,5,10,100 --reference setpoint:1,1,1 \
  --q0 0,0,1 --T 10 --dt 0.005 --plot $F/ex6_6_computed_torque_setpoint.png --quiet
# Example 6.7: exact computed torque, tracking q_d = (A1 sin 4t, A2 sin t, 1 + A3 sin 2t)
eomgen control $R --controller computed-torque --g0 1,5,10,100 --g1 1,5,10,100 --reference "$SINE" \
  --q0 0,0,1 --T 10 --dt 0.005 --plot $F/ex6_7_computed_torque_tracking.png --quiet
# Example 6.8: PD + gravity compensation, setpoint (stiff for g1 = 100 on joint 1: small step)
eomgen control $R --controller pd-gravity --g0 1,5,10,100 --g1 1,5,10,100 --reference setpoint:1,1,1 \
  --q0 0,0,1 --T 10 --dt 0.0005 --plot $F/ex6_8_pd_gravity.png --quiet
# Example 6.9: approximate inversion with the regularised sliding term, masses 20% low in the controller
eomgen control $R --controller sliding --g0 40 --g1 4 --k 7 --epsilon 0.01 --model-error=-20% \
  --reference setpoint:1,1,1 --q0 0,0,1 --T 5 --dt 0.005 --plot $F/ex6_9_sliding.png --quiet
# Example 6.10: passivity, (lambda, k) = (1,10), (2,10), (4,10), (20,100)
eomgen control $R --controller passivity --lambda 1,2,4,20 --k 10,10,10,100 --reference "$SINE" \
  --q0 0,0,1 --T 10 --dt 0.0005 --plot $F/ex6_10_passivity.png --quiet
# Adaptive (Slotine-Li) with the masses 20% high at the start
eomgen control $R --controller adaptive --lambda 2 --k 10 --gamma 5 --model-error 20% --reference "$SINE" \
  --q0 0,0,1 --T 10 --dt 0.004 --plot $F/adaptive_passivity.png --quiet
