:- use_module(library(lists)).
b0(1).
b0(2).
b0(3).
0.2::b1(X0) :- b0(X0).
0.5::b2.
0.05::b3(X0) :- b0(X0).
c4(S6,X1) :- b2, \+ b2, between(1,2,X1), b2, between(0,2,X2), findall(T3,b1(T3),L4), member(X5,L4), (b3(2) ; b3(X2) ; \+ b3(X1)), b1(X2), not(b3(2)), X5 \= X1, sum_list([2,2],S6).
c4(S4,2) :- b2, sum_list([3],S1), findall(T2,b0(T2),L3), sum_list(L3,S4), b2.
0.7::c4(X3,X1) :- b0(X1), (b0(X1) ; \+ b3(X1)), c4(X2,X3).
0.5::d5(S7,2); 0.5::d5(3,2) :- c4(X1,X1), findall(T2,b3(T2),L3), member(X4,L3), (b3(X1) ; \+ b2 ; b3(X1)), b1(X1), findall(T5,b3(T5),L6), sum_list(L6,S7), (b0(1) ; b3(2) ; b1(X1)), b1(X4).
d5(X10,3) :- b3(2), d5(X1,3), findall(T2,b1(T2),L3), member(X4,L3), b1(X5), Y6 is (X1 + 2), between(-1,4,Y6), member(X7,[0,3,2]), findall(T8,b1(T8),L9), member(X10,L9).
d5(X4,N6) :- b3(X1), \+ c4(X1,X1), findall(T2,b0(T2),L3), L3 \= [], c4(X4,X4), between(0,2,X5), length([1,3,0],N6).
0.1::f6(2) :- b2, \+ b0(1), between(1,2,X1), b0(X1).
0.2::f6(X1); 0.3::f6(3) :- b1(X1), 1 =< min(min(0,X1),min(0,X1)), member(X2,[]), f7(X1), ((X1 - X1) + 2) > (X2 - (X1 * 1)).
f7(X7) :- b2, sum_list([3],S1), d5(X2,X3), findall(T4,b0(T4),L5), member(X6,L5), b1(S1), \+ b1(2), member(X7,[3,3,1]), findall(T8,b0(T8),L9), L9 \= [].
evidence(f6(3), false).
query(d5(3,3)).