% Which action opens this door?  A small Naive-Bayes door model in ProbLog
% syntax: a prior over actions, one feature CPT per action, and the features
% a robot measured on the door in front of it as evidence.

0.30::action(push); 0.30::action(pull); 0.15::action(turn); 0.25::action(slide).

% Handle aspect ratio (width / height) given the action.
0.10::ratio(wide); 0.20::ratio(square); 0.70::ratio(tall) :- action(push).
0.15::ratio(wide); 0.15::ratio(square); 0.70::ratio(tall) :- action(pull).
0.05::ratio(wide); 0.90::ratio(square); 0.05::ratio(tall) :- action(turn).
0.70::ratio(wide); 0.10::ratio(square); 0.20::ratio(tall) :- action(slide).

% Horizontal position of the handle on the door.
0.60::side(edge); 0.40::side(centre) :- action(push).
0.80::side(edge); 0.20::side(centre) :- action(pull).
0.90::side(edge); 0.10::side(centre) :- action(turn).
0.30::side(edge); 0.70::side(centre) :- action(slide).

% Background knowledge: a knob (square handle) is turned, never slid.
knob :- ratio(square).
evidence(knob, true).
evidence(side(edge), true).

query(action(_)).
