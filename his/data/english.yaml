# Language-general English for the bahis parser and generator.
#
# No domain word belongs here: object types, colours, furniture, rooms, relations ("on", "in",
# "next to") and commands ("bring", "move") come only from the ontology's rdfs:label and
# skos:altLabel and from the individuals' labels in the knowledge base. This file holds what
# any English conversation with a robot needs: act cues, function words and fillers, and the
# sentence templates of the generator. Phrases are normalised like user text (lower case,
# "that's" -> "that", "don't" -> "dont").

# Words that set the dialogue act type of an utterance.
acts:
  affirm: ["yes", yeah, yep, yup, ya, ok, okay, "o k", sure, right, correct, exactly, indeed,
           alright, "all right", fine, affirmative, "of course", certainly, absolutely, perfect,
           great, good, "that's right", "that's it", "that's the one", "that's correct",
           "go ahead", "please do", "do it", "sounds good", "yes please"]
  negate: ["no", nope, nah, wrong, incorrect, negative, "not really", "no way",
           "that's wrong", "that's not it"]
  hello: [hi, hello, hey, hiya, howdy, greetings, "good morning", "good afternoon",
          "good evening"]
  bye: [bye, goodbye, "good bye", "bye bye", "see you", "see you later", "that's all",
        "that is all", "nothing else", "never mind", nevermind, cancel, stop, quit, exit,
        "good night"]
  repeat: [repeat, "say again", "say that again", "say it again", pardon, "come again",
           "what did you say", "i did not hear", "i didnt hear", "once more"]
  reqalts: [another, other, else, different, "something else", "anything else",
            "another one", "the other one", "a different one", alternative, instead]

# Rules a value out: "not the red one", "I don't want the book on the shelf".
negation: [not, dont, "do not", doesnt, "does not", isnt, "is not", arent, "are not",
           never, except, "other than", "rather than", without, "but not"]

# Points at something: with a pointing gesture it names the pointed thing.
deictic: [that, this, it, these, those, "that one", "this one", them, "that thing",
          "this thing"]
# Points at a place (a destination or a landmark when the user points at furniture).
place: [there, here, "over there", "over here"]

# Introduces the destination of a command ("move it to the shelf", "put it onto ...").
destination: [to, onto, into, towards, toward, "over to"]

# The speaker as the destination: "bring it to me" (a bring task's destination is the user).
speaker: [me, myself, us]

# Asks where something is / which value an attribute has.
where: [where, "where is", "where are", "where's"]
what: [what, which, "what kind of", "which kind of", "what sort of"]

# Separators end a noun phrase and the scope of a negation.
separators: [",", ".", ";", "!", "?", but, and, or, then, also]

# Fillers: understood and ignored.
fillers: [the, a, an, one, ones, my, mine, our, ours, yours, i, we, some, any, please, pls, plz, thanks, thank, "thank you",
          thankyou, cheers, you, your, can, could, would, will, shall, should, may, might, must,
          "can you", "could you", "would you", "will you", "i want", "i would like", "id like",
          "i need", "i mean", "i meant", "i said", "i think", "i guess", want, wanted, like,
          need, needs, mean, meant, is, are, was, were, be, been, am, its, of, for, with, at,
          just, now, too, really, very, actually, maybe, perhaps, um, uh, umm, uhm, er,
          erm, hmm, hm, ah, oh, well, so, lets, let, do, does, did, have, has, had,
          stuff, kindly, quickly, again, still, lying, sitting, standing, placed, located,
          left, somewhere, pick, up, grab, find, something, "the one", "that is", "which is",
          who, whose, "i dont know", "dont know", "do not know", "no idea", "not sure",
          "dont remember", "do not remember", dunno]

# Common English words that must never be "corrected" into a domain word by the typo rule
# ("look" is not a misspelt "book", "call" not a misspelt "ball"). The domain's own words are
# never corrected either, but they need no entry here: every rdfs:label and skos:altLabel of
# the ontology is in the parser's vocabulary, and the typo rule only touches words outside it.
known: [look, looks, took, cook, hook, nook, rook, call, fall, hall, tall, wall, bell, bill,
        hill, mall, pall, tell, sell, well, will, fill, kill, mill, till, read, reed, road,
        rod, bad, bet, bit, bat, but, cut, cat, hat, mat, rat, sat, fat, vat, bag, big, bug,
        mud, mad, mid, rid, rub, hug, rug, jug, dug, tug, bog, dog, fog, hog, log, jog, cap,
        cop, tip, tap, pot, pit, pat, gut, got, set, sit, let, lot, not, nut, net, new, now,
        how, who, why, when, then, than, this, that, these, those, there, their, they, them,
        here, hear, heard, near, dear, fear, gear, year, wear, where, were, what, want,
        went, wait, walk, talk, make, bake, cake, lake, like, bike, hike, mike, more, most,
        must, much, many, some, same, sure, pure, care, core, cure, come, came, game, name,
        time, tame, home, hope, rope, live, love, have, band, land, sand, send, bend, lend,
        mend, tend, find, kind, mind, wind, bind, glue, "true", clue, boom, doom, zoom,
        door, floor, flour, four, your, hour, pour, sour, tour, over, ever, even, open,
        oven, close, clothes, cloth, both, bath, path, math, with, wish, fish, push, bush,
        rush, gold, bold, cold, fold, hold, told, sold, good, food, mood, wood, hood, foot,
        boot, root, soot, shoot, shot, slot, spot, shop, ship, chip, chop, drop, stop, step,
        stay, play, pray, gray, grey, greed, great, treat, bread, break, crown, clown, down,
        town, gown, ring, wing, sing, king, think, thank, drink, pink, sink, link, block,
        clock, click, thick, thin, chin, shin, spin, skin, into, onto, unto, also, okay,
        yeah, fine, nine, line, mine, wine, pine, dine, done, gone, bone, cone, lone, none,
        tone, zone, once, nice, rice, mice, dice, ice, page, cage, wage, sage, hard, card,
        yard, word, work, fork, cork, pork, park, dark, mark, bark, cable, able, fable,
        label, self, elf, half, calf, class, grass, brass, mass, pass, less, mess, dress,
        press, cross, boss, loss, toss, fox, sox, six, fix, mix, wax, tax, fax, boy, joy,
        soy, coy, buy, guy, bye, dye, eye, lie, pie, tie, die, see, bee, fee, tee, wee, sea,
        tea, pea, yet, wet, pet, jet, vet, "yes", "no", "on", "off"]

# Said in place of the article before a noun ("my bedside table", "a book"); the parser reads
# them as fillers, the speech recogniser's language model learns them where the article stands.
determiners: [a, my, your, our]

# Sentence templates of the generator. {object} etc. are noun phrases built from the
# ontology's labels ("the brown book", "the table in the kitchen"); {verb} is a task label.
templates:
  article: the
  one: one                        # the noun when no class is known: "the red one"
  something: something
  not: not
  that_is_not: "that is not {value}"
  do: do                          # the verb when an act names no known task
  hello: "Hello! What can I do for you?"
  bye: "Goodbye!"
  "null": "Sorry, I did not understand."
  repeat: "Sorry, could you say that again?"
  affirm: "Yes."
  negate: "No."
  reqalts: "Is there anything else I can do?"
  request_task: "What can I do for you?"
  request_type: "Which {noun} do you mean?"
  request_attribute: "What {attribute} is {object}?"
  request_location: "Where is {object}?"
  request_destination: "Where should I {verb} {object}?"
  request_generic: "Can you tell me more about {object}?"
  confirm: "Do you want {object}?"
  confirm_task: "Do you want me to {verb} {object}?"
  confirm_task_destination: "Do you want me to {verb} {object} to {destination}?"
  confreq: "{Object}, right? {question}"
  select: "Which {noun} do you mean: {alternatives}?"
  select_or: " or "
  offer: "Do you want {object}?"
  execute_to_user: "I will {verb} you {object}."
  execute_to_place: "I will {verb} {object} to {destination}."
  execute: "I will {verb} {object}."
  inform_location: "{Object} is {location}."
  inform_unknown_location: "I do not know where {object} is."
  inform_none: "Sorry, I cannot find {object}."
  inform: "{Object}."
  deny_moved: "{Object} is not {believed}, it has been moved to {place}."
  deny_now: "{Object} is not {believed}, it is {location}."
  deny_unknown: "{Object} is not {believed}."
  deny_generic: "That is not right."
  you: you
